// The route runner on its own (the loop `rosa mission` and the LED Tracker's "Drive route"
// share), against one simulated world: the real hub, rosad --sim with its simulated tracks,
// the PTU simulator on a pty through the real driver, the two rendered cameras.
#include "rosa/mission/route_runner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "world_rig.h"

using namespace rosa;

namespace {

constexpr const char* kSecret = "route-runner-test-secret-0123456789";

// The world with the rover at 1.5 m ahead of the lander, and the tracker's end of the links.
struct Rig : rosa::testing::WorldRig {
    Rig() : WorldRig({-1500, 0, 180}, kSecret, "lander-tracker") {
        rover = std::make_unique<mobility_client::MobilityLink>(*client, "rosad");
        tracker = std::make_unique<tracking::Tracker>(world->calibration(), world->leftCamera(),
                                                      world->rightCamera(), *ptu, *marker);
    }
    mission::RouteRunner runner(mission::RouteHooks hooks) {
        mission::RouteRunnerSettings s;
        s.cruiseMmS = 150;
        return mission::RouteRunner(world->calibration(), *tracker, *ptu, rover.get(), client.get(),
                                    SteadyClock::instance(), s, std::move(hooks));
    }
    // How far the rover really stands from a stop.
    double offBy(const mission::Stop& stop) const {
        const auto pose = world->trueRoverPose();
        return pose ? std::hypot(pose->xMm - stop.xMm, pose->yMm - stop.yMm) : 1e9;
    }
    std::unique_ptr<mobility_client::MobilityLink> rover;
    std::unique_ptr<tracking::Tracker> tracker;
};

const char* stepName(mission::RouteStep step) {
    switch (step) {
        case mission::RouteStep::Driving:
            return "driving";
        case mission::RouteStep::DriveFailed:
            return "drive failed";
        case mission::RouteStep::Tracking:
            return "tracking";
        case mission::RouteStep::Reaiming:
            return "reaiming";
    }
    return "?";
}

mission::Route routeOf(std::vector<mission::Stop> stops) {
    mission::Route r;
    r.name = "test";
    r.startXMm = -1500;
    r.stops = std::move(stops);
    return r;
}

}  // namespace

TEST(RouteRunner, VisitsTheStopsInOrderReportingEachStepAndPublishingEachFix) {
    Rig rig;
    const mission::Route route = routeOf({{-1800, 0, "1"}, {-2100, 250, "2"}});
    std::vector<std::string> events;  // progress and finished stops, in the order they came
    std::vector<std::string> texts;
    std::vector<double> offBy;  // the rover's true distance from each stop when it was done
    mission::RouteHooks hooks;
    hooks.progress = [&](const mission::RouteProgress& p) {
        events.push_back(std::to_string(p.index) + " " + stepName(p.step));
        texts.push_back(p.text());
    };
    hooks.stopDone = [&](const mission::StopOutcome& o) {
        events.push_back(std::to_string(o.index) + " done");
        offBy.push_back(rig.offBy(o.stop));
    };
    const std::vector<mission::StopOutcome> done = rig.runner(std::move(hooks)).run(route);

    const std::vector<std::string> expected{"1 driving", "1 tracking", "1 done",
                                            "2 driving", "2 tracking", "2 done"};
    EXPECT_EQ(events, expected);
    ASSERT_FALSE(texts.empty());
    EXPECT_EQ(texts.front(), "stop 1/2 (1) at (-1800, 0) mm: driving");
    ASSERT_EQ(done.size(), 2u);
    for (std::size_t i = 0; i < done.size(); ++i) {
        const mission::StopOutcome& o = done[i];
        EXPECT_EQ(o.index, static_cast<int>(i) + 1);
        EXPECT_EQ(o.stop.label, route.stops[i].label);
        EXPECT_FALSE(o.driveFailed) << o.drive;
        ASSERT_TRUE(o.record.ok) << "stop " << o.index << ": " << o.record.error;
        EXPECT_TRUE(o.fixPublished);
        // The rover really stood at the stop, and the fix says where it stood.
        EXPECT_LT(offBy[i], 150.0) << "stop " << o.index;
        const Eigen::Vector2d planned(o.stop.xMm, o.stop.yMm);
        EXPECT_LT((o.record.localization.roverBaseMm.head<2>() - planned).norm(), 200.0);
    }
}

TEST(RouteRunner, CancelledMidRouteItEndsWithinOneStepAndDropsTheStopUnderWay) {
    Rig rig;
    const mission::Route route = routeOf({{-1800, 0, "1"}, {-2100, 0, "2"}, {-2400, 0, "3"}});
    bool cancel = false;
    std::vector<std::string> trackerStepsAfterCancel;
    std::vector<std::string> events;
    rig.tracker->setObserver([&](const std::string& step) {
        if (cancel)
            trackerStepsAfterCancel.push_back(step);
    });
    mission::RouteHooks hooks;
    hooks.cancelled = [&] { return cancel; };
    hooks.progress = [&](const mission::RouteProgress& p) {
        events.push_back(std::to_string(p.index) + " " + stepName(p.step));
        if (p.index == 2 && p.step == mission::RouteStep::Tracking)
            cancel = true;  // the operator's Stop key as stop 2's tracking begins
    };
    int stopsDone = 0;
    hooks.stopDone = [&](const mission::StopOutcome&) { ++stopsDone; };
    const std::vector<mission::StopOutcome> done = rig.runner(std::move(hooks)).run(route);

    ASSERT_EQ(done.size(), 1u);  // stop 2 was under way: dropped, no fix
    EXPECT_EQ(done[0].index, 1);
    EXPECT_EQ(stopsDone, 1);
    const std::vector<std::string> expected{"1 driving", "1 tracking", "2 driving", "2 tracking"};
    EXPECT_EQ(events, expected);  // nothing after the cancellation
    // The tracker ended at its first step, saying why.
    ASSERT_EQ(trackerStepsAfterCancel.size(), 2u);
    EXPECT_EQ(trackerStepsAfterCancel[0], "all LEDs off");
    EXPECT_EQ(trackerStepsAfterCancel[1].rfind("failed: tracking stopped by the operator", 0), 0u)
        << trackerStepsAfterCancel[1];
    EXPECT_LT(rig.offBy(route.stops[1]), 150.0);  // never drove on to stop 3
}

TEST(RouteRunner, ARefusedStopIsReportedAndTheRouteGoesOn) {
    Rig rig;
    // Stop 2 lies 16 m out, beyond the tether's 15 m: rosad's geofence refuses the drive.
    const mission::Route route = routeOf({{-1800, 0, "1"}, {-16000, 0, "2"}, {-2100, 0, "3"}});
    std::vector<std::string> failures;
    mission::RouteHooks hooks;
    hooks.progress = [&](const mission::RouteProgress& p) {
        if (p.step == mission::RouteStep::DriveFailed)
            failures.push_back(std::to_string(p.index) + ": " + p.detail);
    };
    const std::vector<mission::StopOutcome> done = rig.runner(std::move(hooks)).run(route);

    ASSERT_EQ(done.size(), 3u);
    ASSERT_EQ(failures.size(), 1u);
    EXPECT_EQ(failures[0].rfind("2: ", 0), 0u) << failures[0];
    EXPECT_NE(failures[0].find("geofence"), std::string::npos) << failures[0];
    EXPECT_FALSE(done[0].driveFailed);
    EXPECT_TRUE(done[1].driveFailed);
    EXPECT_EQ(done[1].drive.rfind("drive failed: ", 0), 0u) << done[1].drive;
    EXPECT_FALSE(done[2].driveFailed) << done[2].drive;
    ASSERT_TRUE(done[2].record.ok) << done[2].record.error;
    EXPECT_TRUE(done[2].fixPublished);
    EXPECT_LT(rig.offBy(route.stops[2]), 150.0);
}

TEST(RouteRunner, ARoverStoppedBySomeoneElseEndsTheRouteAndSaysWho) {
    Rig rig;
    const mission::Route route = routeOf({{-1800, 0, "1"}, {-2600, 0, "2"}, {-3000, 0, "3"}});
    // Another hub client (a local user who has the secret) that stops the rover while it
    // drives to stop 2.
    hub::ClientOptions c;
    c.hub = rig.world->hubEndpoint();
    c.secret = kSecret;
    c.moduleName = "intruder";
    hub::Client intruderHub(c);
    intruderHub.connect();
    mobility_client::MobilityLink intruder(intruderHub, "rosad");
    std::thread stopper;
    mission::RouteHooks hooks;
    std::vector<std::string> steps;
    hooks.progress = [&](const mission::RouteProgress& p) {
        steps.push_back(std::to_string(p.index) + " " + stepName(p.step));
        if (p.index == 2 && p.step == mission::RouteStep::Driving && !stopper.joinable()) {
            stopper = std::thread([&] {
                // Until the rover reports itself moving (bounded), then the stop.
                const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
                while (std::chrono::steady_clock::now() < end) {
                    const auto status = intruder.status(std::chrono::milliseconds(200));
                    if (status && status->value("state", "") == "moving")
                        break;
                }
                intruder.stop();
            });
        }
    };
    int stopsDone = 0;
    hooks.stopDone = [&](const mission::StopOutcome&) { ++stopsDone; };
    auto runner = rig.runner(std::move(hooks));
    const std::vector<mission::StopOutcome> done = runner.run(route);
    if (stopper.joinable())
        stopper.join();

    ASSERT_TRUE(runner.foreignStop().has_value()) << "the route did not notice the stop";
    EXPECT_NE(runner.foreignStop()->find("stopped by intruder"), std::string::npos)
        << *runner.foreignStop();
    // The route ended at stop 2: reported as failed, stop 3 never driven to.
    ASSERT_EQ(done.size(), 2u);
    EXPECT_TRUE(done[1].driveFailed);
    EXPECT_FALSE(done[1].record.ok);
    EXPECT_EQ(stopsDone, 2);
    for (const auto& s : steps)
        EXPECT_NE(s.rfind("3 ", 0), 0u) << s;
}
