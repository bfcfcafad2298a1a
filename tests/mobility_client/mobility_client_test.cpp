// rosa::mobility_client against a real hub and rosad's mobility module on the simulated
// tracks, on a ManualClock stepped by the test (20 ms a step): the keep-alive period,
// refusals with the daemon's reason, time-outs, a lost hub, reply matching between two
// clients, and the braking distance measured on the simulated rover.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "module_harness.h"
#include "rosa/mobility_client/mobility_client.h"
#include "rosa/rosad/simulated_rover.h"

using namespace rosa;
using namespace std::chrono_literals;
using mobility_client::ClientOptions;
using mobility_client::Event;
using mobility_client::MobilityClient;
using nlohmann::json;

namespace {

constexpr Duration kStep = 20ms;

class MobilityClientTest : public ::testing::Test {
  protected:
    void SetUp() override { startDaemon(json::object()); }

    void startDaemon(const json& config) {
        clients.clear();
        hubs.clear();
        daemon.reset();
        daemon = std::make_unique<rosa::testing::MobilityDaemon>(clock, config, "rosad", &world);
    }

    MobilityClient& addClient(const std::string& name, ClientOptions options = {}) {
        hubs.push_back(std::make_unique<hub::Client>(daemon->options(name)));
        hubs.back()->connect();
        clients.push_back(std::make_unique<MobilityClient>(*hubs.back(), clock, options));
        EXPECT_TRUE(clients.back()->subscribe());
        events.emplace_back();
        return *clients.back();
    }

    // One 20 ms step: the daemon reads what came and ticks, every client reads what the
    // daemon published and polls, then the clock moves on.
    void step() {
        daemon->step(2ms);
        for (std::size_t i = 0; i < clients.size(); ++i) {
            auto& c = *clients[i];
            // The daemon's publications reach the hub client on its own thread: give the
            // first one a moment of real time to arrive.
            while (auto m = hubs[i]->receive(c.filter(), 2ms))
                c.handle(*m);
            c.poll();
            for (auto& e : c.takeEvents())
                events[i].push_back(std::move(e));
        }
        clock.advance(kStep);
    }

    // Steps until `done` or `maxSim` of simulated time (and at most 20 s of real time).
    bool stepUntil(const std::function<bool()>& done, Duration maxSim = 30s) {
        const auto realDeadline = std::chrono::steady_clock::now() + 20s;
        const TimePoint simDeadline = clock.now() + maxSim;
        while (clock.now() < simDeadline && std::chrono::steady_clock::now() < realDeadline) {
            if (done())
                return true;
            step();
        }
        return done();
    }

    // The first event of client `i` for `id` of one of `kinds`, stepping until it comes.
    std::optional<Event> waitEvent(std::size_t i, std::uint64_t id,
                                   std::initializer_list<Event::Kind> kinds,
                                   Duration maxSim = 30s) {
        std::optional<Event> found;
        stepUntil(
            [&] {
                for (const auto& e : events[i])
                    if (e.commandId == id && e.kind != Event::Kind::OtherClient &&
                        std::find(kinds.begin(), kinds.end(), e.kind) != kinds.end()) {
                        found = e;
                        return true;
                    }
                return false;
            },
            maxSim);
        return found;
    }

    void startRover(std::size_t i = 0) {
        const auto id = clients[i]->start();
        const auto e = waitEvent(i, id, {Event::Kind::Accepted, Event::Kind::Refused});
        ASSERT_TRUE(e);
        ASSERT_EQ(e->kind, Event::Kind::Accepted) << e->reason;
    }

    ManualClock clock;
    rosad::SimulatedRover world;  // outlives the daemon
    std::unique_ptr<rosa::testing::MobilityDaemon> daemon;
    std::vector<std::unique_ptr<hub::Client>> hubs;
    std::vector<std::unique_ptr<MobilityClient>> clients;
    std::vector<std::vector<Event>> events;
};

TEST_F(MobilityClientTest, SendsKeepAlivesAtThePeriodWhileDrivingAndTheWatchdogIsFed) {
    auto& c = addClient("ground");
    startRover();
    for (int i = 0; i < 50; ++i)
        step();
    EXPECT_EQ(c.keepAlivesSent(), 0u) << "no motion, no keep-alives (WhileDriving)";

    const auto id = c.drive(json{{"mode", "straight"}, {"speed_mm_s", 100}});
    ASSERT_TRUE(waitEvent(0, id, {Event::Kind::Accepted}));
    const auto sentBefore = c.keepAlivesSent();
    const TimePoint from = clock.now();
    stepUntil([&] { return clock.now() - from >= 3s; });
    // One every 200 ms: 15 in 3 s, give or take the one at either edge.
    const auto sent = c.keepAlivesSent() - sentBefore;
    EXPECT_GE(sent, 14u);
    EXPECT_LE(sent, 16u);
    // Three times the rover's 1000 ms watchdog has passed, and it still drives.
    ASSERT_TRUE(c.status());
    EXPECT_EQ(c.status()->state, "moving");
    EXPECT_TRUE(c.driving());
    for (const auto& e : events[0])
        EXPECT_NE(e.kind, Event::Kind::Stopped) << e.reason;

    // The operator stops it: the motion ends, and with it the keep-alives.
    c.stop();
    const auto end = waitEvent(0, id, {Event::Kind::Stopped, Event::Kind::Done});
    ASSERT_TRUE(end);
    EXPECT_EQ(end->kind, Event::Kind::Stopped);
    EXPECT_NE(end->reason.find("stopped by ground"), std::string::npos) << end->reason;
    EXPECT_FALSE(c.driving());
    const auto afterStop = c.keepAlivesSent();
    for (int i = 0; i < 25; ++i)
        step();
    EXPECT_EQ(c.keepAlivesSent(), afterStop);
}

TEST_F(MobilityClientTest, ARefusedCommandIsReportedWithTheDaemonsReason) {
    auto& c = addClient("ground");
    startRover();
    // 20 m straight ahead leaves the 15 m tether reach.
    const auto id =
        c.drive(json{{"mode", "straight_distance"}, {"speed_mm_s", 100}, {"distance_mm", 20000}});
    const auto e = waitEvent(0, id, {Event::Kind::Accepted, Event::Kind::Refused});
    ASSERT_TRUE(e);
    EXPECT_EQ(e->kind, Event::Kind::Refused);
    EXPECT_EQ(e->command, "drive");
    EXPECT_NE(e->reason.find("tether reach of 15000 mm"), std::string::npos) << e->reason;
    EXPECT_FALSE(c.driving()) << "a refused drive is no motion to keep alive";
    EXPECT_FALSE(c.awaitingAnswer(id));

    // The same through the blocking layer (on real time, the daemon on its own thread):
    // LinkError carries the reason.
    mobility_client::MobilityLink link(*hubs[0], SteadyClock::instance(), {});
    daemon->runThread();
    std::string said;
    try {
        link.drive(json{{"mode", "straight_distance"}, {"speed_mm_s", 100}, {"distance_mm", 20000}},
                   10s);
    } catch (const mobility_client::LinkError& error) {
        said = error.what();
    }
    daemon->stopThread();
    EXPECT_NE(said.find("drive refused: geofence"), std::string::npos) << said;
}

TEST_F(MobilityClientTest, ACommandNobodyAnswersTimesOutAtTheReplyTimeout) {
    // A module that takes the commands and never answers.
    hub::Client mute(daemon->options("mute"));
    mute.connect();
    ClientOptions o;
    o.rover = "mute";
    o.replyTimeout = 1500ms;
    auto& c = addClient("ground", o);
    const auto id = c.start();
    const TimePoint sent = clock.now();
    const auto e = waitEvent(0, id, {Event::Kind::NoAnswer, Event::Kind::Accepted}, 5s);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->kind, Event::Kind::NoAnswer);
    const Duration took = clock.now() - sent;
    EXPECT_GE(took, 1500ms);
    EXPECT_LE(took, 1500ms + 2 * kStep);
    EXPECT_NE(e->reason.find("no answer from the rover daemon 'mute' within 1500 ms"),
              std::string::npos)
        << e->reason;
    EXPECT_FALSE(c.awaitingAnswer(id));
}

TEST_F(MobilityClientTest, ALostHubEndsTheWaitForAMotionWithinTheGrace) {
    ClientOptions o;
    o.hubLostGrace = 1s;
    auto& c = addClient("ground", o);
    startRover();
    const auto id = c.drive(json{{"mode", "straight"}, {"speed_mm_s", 100}});
    ASSERT_TRUE(waitEvent(0, id, {Event::Kind::Accepted}));
    daemon->server().stop();
    // The hub client notices on its own thread: wait for that (real time, bounded).
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (hubs[0]->connected() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(5ms);
    ASSERT_FALSE(hubs[0]->connected());
    const TimePoint lost = clock.now();
    std::optional<Event> gaveUp;
    while (!gaveUp && clock.now() - lost < 5s) {
        c.poll();  // the daemon is gone with its hub: only the client runs
        for (auto& e : c.takeEvents())
            if (e.kind == Event::Kind::LinkLost && e.commandId == id)
                gaveUp = e;
        clock.advance(kStep);
    }
    ASSERT_TRUE(gaveUp);
    const Duration took = clock.now() - lost;
    EXPECT_GE(took, 1s);
    EXPECT_LE(took, 1s + 2 * kStep);
    EXPECT_EQ(gaveUp->reason, "lost the link to the hub");
    EXPECT_FALSE(c.driving());
}

TEST_F(MobilityClientTest, ReplyMatchingIgnoresAnotherClientsReplies) {
    auto& a = addClient("ground-a");
    auto& b = addClient("ground-b");
    startRover(0);
    startRover(1);
    events[0].clear();
    events[1].clear();
    // Both number their commands from 1 on: the ids collide, the "to" tells them apart.
    const auto idA = a.drive(json{{"mode", "straight"}, {"speed_mm_s", 50}});
    const auto idB =
        b.drive(json{{"mode", "straight_distance"}, {"speed_mm_s", 100}, {"distance_mm", 20000}});
    EXPECT_EQ(idA, idB);
    const auto accepted = waitEvent(0, idA, {Event::Kind::Accepted, Event::Kind::Refused});
    const auto refused = waitEvent(1, idB, {Event::Kind::Accepted, Event::Kind::Refused});
    ASSERT_TRUE(accepted);
    ASSERT_TRUE(refused);
    EXPECT_EQ(accepted->kind, Event::Kind::Accepted) << accepted->reason;
    EXPECT_EQ(refused->kind, Event::Kind::Refused);
    for (int i = 0; i < 10; ++i)
        step();
    // A saw B's refusal only as another client's; B never saw A's acceptance as its own.
    bool aSawB = false;
    for (const auto& e : events[0]) {
        EXPECT_NE(e.kind, Event::Kind::Refused) << "A took B's refusal for its own";
        if (e.kind == Event::Kind::OtherClient && e.to == "ground-b" &&
            e.otherKind == Event::Kind::Refused)
            aSawB = true;
    }
    EXPECT_TRUE(aSawB);
    for (const auto& e : events[1])
        EXPECT_NE(e.kind, Event::Kind::Accepted) << "B took A's acceptance for its own";
    EXPECT_TRUE(a.driving());
    EXPECT_FALSE(b.driving());
    a.stop();
}

// The operator's re-localization (docs/mobility.md, "Fix gate"): the client's command is
// one rosad accepts, and the rover's status then says it is armed.
TEST_F(MobilityClientTest, RelocalizeIsAcceptedAndTheStatusSaysItIsArmed) {
    auto& a = addClient("ground-a");
    startRover(0);
    const auto id = a.relocalize();
    const auto answer = waitEvent(0, id, {Event::Kind::Accepted, Event::Kind::Refused});
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->kind, Event::Kind::Accepted) << answer->reason;
    EXPECT_TRUE(stepUntil([&] {
        const auto& s = a.statusDocument();
        return s && s->value("relocalize_armed", false);
    }));
}

// docs/mobility.md "Braking": every stop ramps the tracks down at the deceleration
// setting, so from v the rover comes to rest within v^2 / (2 * deceleration). Measured on
// the simulated rover's true pose, not computed.
struct Braking {
    double speed_mm_s;
    double deceleration_mm_s2;
};

class BrakingDistance : public MobilityClientTest, public ::testing::WithParamInterface<Braking> {};

TEST_P(BrakingDistance, TheRoverStopsWithinTheDocumentedDistance) {
    const auto [speed, decel] = GetParam();
    auto& c = addClient("ground");
    startRover();
    mobility::AccelerationSettings a;
    a.left_deceleration_mm_s2 = a.right_deceleration_mm_s2 = decel;
    const auto set = c.setAccelerations(a);
    const auto taken = waitEvent(0, set, {Event::Kind::Accepted, Event::Kind::Refused});
    ASSERT_TRUE(taken);
    ASSERT_EQ(taken->kind, Event::Kind::Accepted) << taken->reason;

    const auto id = c.drive(json{{"mode", "straight"}, {"speed_mm_s", speed}});
    ASSERT_TRUE(waitEvent(0, id, {Event::Kind::Accepted}));
    // Up to speed (200 mm/s^2: 1.5 s to 300 mm/s), then a while at it.
    ASSERT_TRUE(stepUntil([&] { return c.status() && c.status()->speed_mm_s >= speed - 0.5; }));
    for (int i = 0; i < 25; ++i)
        step();
    ASSERT_NEAR(c.status()->speed_mm_s, speed, 1.0);

    const auto before = world.truePose();
    ASSERT_TRUE(before);
    c.stop();
    ASSERT_TRUE(waitEvent(0, id, {Event::Kind::Stopped}));
    ASSERT_TRUE(stepUntil([&] { return c.status() && c.status()->state == "idle"; }));
    const auto after = world.truePose();
    const double travelled = std::hypot(after->xMm - before->xMm, after->yMm - before->yMm);
    const double documented = speed * speed / (2.0 * decel);
    // The stop is read within one 20 ms step of being sent: up to a step at full speed.
    const double oneStep = speed * std::chrono::duration<double>(kStep).count();
    EXPECT_LE(travelled, documented + oneStep + 1.0)
        << "from " << speed << " mm/s at " << decel << " mm/s^2";
    EXPECT_GE(travelled, documented - oneStep - 1.0)
        << "from " << speed << " mm/s at " << decel << " mm/s^2 (braked harder than set)";
}

INSTANTIATE_TEST_SUITE_P(SpeedsAndDecelerations, BrakingDistance,
                         ::testing::Values(Braking{300, 400}, Braking{200, 400},
                                           Braking{300, 150}));

}  // namespace
