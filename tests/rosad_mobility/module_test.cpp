// The mobility module over a real in-process hub, on a ManualClock stepped by the test.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "module_harness.h"
#include "rosa/mobility/protocol.h"
#include "rosa/testing/paths.h"

using namespace rosa;
using namespace std::chrono_literals;
using nlohmann::json;
namespace proto = rosa::mobility::protocol;

namespace {

class MobilityModuleTest : public ::testing::Test {
  protected:
    void SetUp() override { start(json::object()); }

    // `groundSendsFixes`: the test's "ground" module is one of fix_sources (unless the
    // config names them itself).
    void start(const json& config, rosad::SimulatedRover* world = nullptr,
               bool groundSendsFixes = true) {
        ground.reset();
        daemon.reset();
        json c = config;
        if (groundSendsFixes && !c.contains("fix_sources"))
            c["fix_sources"] = {"ground"};
        daemon = std::make_unique<rosa::testing::MobilityDaemon>(clock, c, "rosad", world);
        ground = std::make_unique<hub::Client>(daemon->options("ground"));
        ground->connect();
        ASSERT_TRUE(ground->subscribe({msg::MobilityStatus, std::nullopt, ""}));
        ASSERT_TRUE(ground->subscribe({msg::MobilityReply, std::nullopt, ""}));
    }

    void command(std::uint16_t minor, json body, bool keepAlive = true) {
        body["command_id"] = ++lastId;
        ASSERT_EQ(
            ground->send("rosad", msg::MobilityCommand, minor, hub::Message::bytes(body.dump())),
            hub::SendStatus::Queued);
        (void)keepAlive;
    }

    // Steps 20 ms at a time (sending keep-alives when asked) until a reply for `id` with one
    // of `minors` arrives; bounded in real time and simulated time.
    // `eachTick` runs before every step (another module's traffic, say).
    std::optional<proto::Reply> waitReply(std::uint64_t id, std::vector<std::uint16_t> minors,
                                          double maxSimSeconds = 60, bool keepAlive = true,
                                          const std::function<void()>& eachTick = {}) {
        const auto deadline = std::chrono::steady_clock::now() + 10s;
        for (double t = 0; t < maxSimSeconds && std::chrono::steady_clock::now() < deadline;
             t += 0.02) {
            if (keepAlive && static_cast<int>(t * 50) % 10 == 0)
                ground->send("rosad", msg::KeepAlive, proto::Alive, {});
            if (eachTick)
                eachTick();
            daemon->step(2ms);
            while (auto m = ground->tryReceive({msg::MobilityReply, std::nullopt, ""})) {
                const auto r = proto::replyFromJson(m->minor, json::parse(m->payloadText()));
                replies.push_back(r);
                if (r.command_id != id)
                    continue;
                for (auto minor : minors)
                    if (r.minor == minor)
                        return r;
            }
            clock.advance(20ms);
        }
        return std::nullopt;
    }

    proto::Status latestStatus() {
        std::optional<proto::Status> s;
        for (int i = 0; i < 50 && !s; ++i) {
            daemon->step(5ms);
            while (auto m = ground->tryReceive({msg::MobilityStatus, std::nullopt, ""}))
                s = proto::statusFromJson(json::parse(m->payloadText()));
            if (!s)
                clock.advance(100ms);
        }
        EXPECT_TRUE(s);
        return s.value_or(proto::Status{});
    }

    // The statuses until one says the position comes from a localization fix (at most 20).
    proto::Status localizedStatus() {
        proto::Status s = latestStatus();
        for (int i = 1; i < 20 && s.position_source != "localization"; ++i)
            s = latestStatus();
        return s;
    }

    void startRover() {
        command(proto::Start, {});
        ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    }

    ManualClock clock;
    // Outlives the daemon, whose modules read and clear its sources until they stop.
    rosad::SimulatedRover simulatedWorld;
    std::unique_ptr<rosa::testing::MobilityDaemon> daemon;
    std::unique_ptr<hub::Client> ground;
    std::uint64_t lastId = 0;
    std::vector<proto::Reply> replies;
};

TEST_F(MobilityModuleTest, DrivesADistanceAndSaysWhenDone) {
    startRover();
    command(proto::Drive,
            {{"mode", "straight_distance"}, {"speed_mm_s", 150}, {"distance_mm", 500}});
    const auto accepted = waitReply(lastId, {proto::Accepted, proto::Refused});
    ASSERT_TRUE(accepted);
    ASSERT_EQ(accepted->minor, proto::Accepted) << accepted->reason;
    EXPECT_EQ(accepted->to, "ground");
    const auto done = waitReply(lastId, {proto::Done, proto::Stopped});
    ASSERT_TRUE(done);
    EXPECT_EQ(done->minor, proto::Done) << done->reason;
    EXPECT_NE(done->reason.find("drove 50"), std::string::npos) << done->reason;
    const auto s = latestStatus();
    EXPECT_NEAR(s.pose.y_mm, 500, 5);
    EXPECT_EQ(s.position_source, "odometry");
}

TEST_F(MobilityModuleTest, PublishesStatusAtASteadyRateWithTheDocumentedKeys) {
    // Drain, then count the status messages over 2 s of simulated time (100 ms period).
    latestStatus();
    while (ground->receive({msg::MobilityStatus, std::nullopt, ""}, 100ms)) {
    }
    int count = 0;
    json last;
    for (int period = 0; period < 20; ++period) {
        for (int i = 0; i < 5; ++i) {  // 100 ms of simulated time
            clock.advance(20ms);
            daemon->step(Duration::zero());
        }
        if (auto m = ground->receive({msg::MobilityStatus, std::nullopt, ""}, 1s)) {
            ++count;
            last = json::parse(m->payloadText());
        }
    }
    EXPECT_EQ(count, 20);  // one per 100 ms period ...
    EXPECT_FALSE(ground->receive({msg::MobilityStatus, std::nullopt, ""}, 100ms));  // no more
    for (const char* key : {"x_mm", "y_mm", "heading_deg", "left_speed_mm_s", "right_speed_mm_s",
                            "speed_mm_s", "state"})
        EXPECT_TRUE(last.contains(key)) << key;
    EXPECT_EQ(last["state"], "inactive");
    EXPECT_EQ(last["heading_deg"], 90.0);
    EXPECT_EQ(last["tether"]["reach_mm"], 15000.0);
}

TEST_F(MobilityModuleTest, StopEndsTheMotionAtOnce) {
    startRover();
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 200}});
    const std::uint64_t driveId = lastId;
    ASSERT_TRUE(waitReply(driveId, {proto::Accepted}));
    waitReply(999, {}, 1.0);  // drive for a second
    command(proto::Stop, {});
    const auto stopped = waitReply(driveId, {proto::Stopped}, 0.1);
    ASSERT_TRUE(stopped);
    EXPECT_NE(stopped->reason.find("stopped by ground"), std::string::npos) << stopped->reason;
    waitReply(999, {}, 1.0);
    const auto s = latestStatus();
    EXPECT_EQ(s.state, "idle");
    EXPECT_EQ(s.last_stop_reason, "stopped by ground");
}

TEST_F(MobilityModuleTest, WatchdogStopsWithoutKeepAlives) {
    startRover();
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    const auto stopped = waitReply(lastId, {proto::Stopped}, 5.0, /*keepAlive=*/false);
    ASSERT_TRUE(stopped);
    EXPECT_NE(stopped->reason.find("watchdog"), std::string::npos) << stopped->reason;
}

TEST_F(MobilityModuleTest, LostLinkStopsTheTracks) {
    startRover();
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    daemon->module().linkChanged(true);
    const auto stopped = waitReply(lastId, {proto::Stopped}, 0.1);
    ASSERT_TRUE(stopped);
    EXPECT_NE(stopped->reason.find("link"), std::string::npos) << stopped->reason;
}

TEST_F(MobilityModuleTest, ParametersOnlyWhileIdle) {
    startRover();
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    command(proto::SetParameters, {{"parameters", {{"left_slip", 0.1}}}});
    auto r = waitReply(lastId, {proto::Accepted, proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->minor, proto::Refused);
    EXPECT_NE(r->reason.find("only be changed while the rover is idle"), std::string::npos);
    command(proto::Stop, {});
    waitReply(lastId, {proto::Accepted});
    waitReply(999, {}, 1.0);
    command(proto::SetParameters, {{"parameters", {{"left_slip", 0.1}}}});
    r = waitReply(lastId, {proto::Accepted, proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->minor, proto::Accepted) << r->reason;
    command(proto::SetAccelerations, {{"accelerations", {{"left_acceleration_mm_s2", -3}}}});
    r = waitReply(lastId, {proto::Accepted, proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->minor, proto::Refused);
    EXPECT_NE(r->reason.find("left_acceleration_mm_s2 is -3"), std::string::npos) << r->reason;
    command(proto::GetConfig, {});
    r = waitReply(lastId, {proto::Config});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->body["parameters"]["left_slip"], 0.1);
    EXPECT_EQ(r->body["accelerations"]["left_acceleration_mm_s2"], 200.0);
}

TEST_F(MobilityModuleTest, RefusalsSayWhy) {
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    auto r = waitReply(lastId, {proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_NE(r->reason.find("not started"), std::string::npos);
    startRover();
    command(proto::Drive,
            {{"mode", "straight_distance"}, {"speed_mm_s", 100}, {"distance_mm", 16000}});
    r = waitReply(lastId, {proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_NE(r->reason.find("tether reach of 15000 mm"), std::string::npos) << r->reason;
    ASSERT_EQ(
        ground->send("rosad", msg::MobilityCommand, proto::Drive, hub::Message::bytes("{oops")),
        hub::SendStatus::Queued);
    r = waitReply(0, {proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_NE(r->reason.find("malformed"), std::string::npos);
    command(proto::Drive, {{"mode", "hover"}});
    r = waitReply(lastId, {proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_NE(r->reason.find("unknown drive mode"), std::string::npos);
}

TEST_F(MobilityModuleTest, LocalizationFixesBecomeThePose) {
    startRover();
    // 1.2 m from the odometry's estimate: taken only after the operator's relocalize.
    command(proto::Relocalize, {});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    const json fix{{"x_mm", 1200.0}, {"y_mm", -300.0}, {"heading_deg", 45.0}};
    ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                hub::Delivery::Reliable));
    proto::Status s = localizedStatus();
    EXPECT_EQ(s.position_source, "localization");
    EXPECT_NEAR(s.pose.x_mm, 1200, 1e-6);
    EXPECT_NEAR(s.distance_from_lander_mm, std::hypot(1200, 300), 0.01);
}

TEST_F(MobilityModuleTest, OnlyTheDriversKeepAlivesFeedTheWatchdog) {
    hub::Client other(daemon->options("intruder"));
    other.connect();
    startRover();
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    const std::uint64_t driveId = lastId;
    ASSERT_TRUE(waitReply(driveId, {proto::Accepted}));
    // The driver's own keep-alives keep it going ...
    EXPECT_FALSE(waitReply(driveId, {proto::Stopped}, 3.0));
    // ... another module's, sent every tick, prove nothing about the driver's link.
    const auto stopped = waitReply(driveId, {proto::Stopped}, 1.5, /*keepAlive=*/false,
                                   [&] { other.send("rosad", msg::KeepAlive, proto::Alive, {}); });
    ASSERT_TRUE(stopped);
    EXPECT_NE(stopped->reason.find("watchdog"), std::string::npos) << stopped->reason;
}

TEST_F(MobilityModuleTest, RefusedOrMalformedCommandsAndKeepAlivesDoNotFeedTheWatchdog) {
    startRover();
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    const std::uint64_t driveId = lastId;
    ASSERT_TRUE(waitReply(driveId, {proto::Accepted}));
    int tick = 0;
    auto send = [&](std::uint16_t major, std::uint16_t minor, const std::string& payload) {
        ground->send("rosad", major, minor, hub::Message::bytes(payload));
    };
    const auto stopped = waitReply(driveId, {proto::Stopped}, 1.5, /*keepAlive=*/false, [&] {
        switch (++tick % 4) {
            case 0:  // refused: parameters while moving
                send(msg::MobilityCommand, proto::SetParameters,
                     R"({"parameters":{"left_slip":0.1}})");
                break;
            case 1:  // malformed
                send(msg::MobilityCommand, proto::Drive, "{oops");
                break;
            case 2:  // a keep-alive of an unknown minor
                send(msg::KeepAlive, 7, "");
                break;
            default:  // a keep-alive with a payload it should not have
                send(msg::KeepAlive, proto::Alive, "x");
        }
    });
    ASSERT_TRUE(stopped);
    EXPECT_NE(stopped->reason.find("watchdog"), std::string::npos) << stopped->reason;
}

TEST_F(MobilityModuleTest, FixesOutOfRangeOrInAnotherFrameAreNeverApplied) {
    startRover();
    const json bad[] = {
        {{"frame", "site"}, {"x_mm", -1e308}, {"y_mm", 0}, {"z_mm", 0}, {"time_ms", 5}},
        {{"frame", "site"}, {"x_mm", 100}, {"y_mm", 100001}, {"z_mm", 0}},
        {{"frame", "site"}, {"x_mm", 100}, {"y_mm", 100}, {"z_mm", 1e9}},
        {{"frame", "lander"}, {"x_mm", 100}, {"y_mm", 100}},
        {{"frame", "site"}, {"x_mm", 100}, {"y_mm", 100}, {"heading_deg", 1e300}},
        {{"frame", "site"}, {"x_mm", 100}, {"y_mm", 100}, {"residual_px", -1}},
        {{"frame", "site"}, {"x_mm", "100"}, {"y_mm", 100}},
        {{"rover", {{"base_mm", {1e308, 0, 0}}, {"heading_deg", 0}}}},
        {{"x_mm", 1e308}, {"y_mm", 0}, {"heading_deg", 0}},
    };
    for (const auto& fix : bad)
        ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                    hub::Delivery::Reliable));
    waitReply(999, {}, 0.5);
    auto s = latestStatus();
    EXPECT_EQ(s.position_source, "odometry");
    EXPECT_NEAR(s.pose.x_mm, 0, 1e-6);
    EXPECT_NEAR(s.pose.y_mm, 0, 1e-6);
    // The geofence holds as before.
    command(proto::Drive,
            {{"mode", "straight_distance"}, {"speed_mm_s", 100}, {"distance_mm", 16000}});
    auto r = waitReply(lastId, {proto::Accepted, proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->minor, proto::Refused);
    // A fix of one LED (no heading) moves the position and keeps the heading (1.5 m from
    // the estimate: after a relocalize).
    command(proto::Relocalize, {});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    const json one{{"frame", "site"}, {"x_mm", -1500.0}, {"y_mm", 20.0},
                   {"z_mm", 5.0},     {"time_ms", 1234}, {"residual_px", 0.4}};
    ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(one.dump()),
                                hub::Delivery::Reliable));
    s = localizedStatus();
    EXPECT_EQ(s.position_source, "localization");
    EXPECT_NEAR(s.pose.x_mm, -1500, 1e-6);
    EXPECT_NEAR(s.pose.y_mm, 20, 1e-6);
    EXPECT_NEAR(s.pose.heading_rad, mobility::kPi / 2, 1e-4);
}

TEST_F(MobilityModuleTest, TheStartPoseIsInTheSiteFrameAndTheFenceIsCentredOnTheLander) {
    start({{"start_pose", {{"x_mm", -1000}, {"y_mm", 0}, {"heading_deg", 180}}},
           {"tether_reach_mm", 2000}},
          &simulatedWorld);
    const auto truth = simulatedWorld.truePose();
    ASSERT_TRUE(truth);
    EXPECT_NEAR(truth->xMm, -1000, 1e-9);
    EXPECT_NEAR(truth->yMm, 0, 1e-9);
    EXPECT_NEAR(std::abs(truth->headingDeg), 180, 1e-9);
    auto s = latestStatus();
    EXPECT_NEAR(s.pose.x_mm, -1000, 1e-6);
    EXPECT_NEAR(std::abs(mobility::radToDeg(s.pose.heading_rad)), 180, 1e-6);
    EXPECT_NEAR(s.distance_from_lander_mm, 1000, 1e-6);
    EXPECT_EQ(s.geofence.centre_x_mm, 0.0);
    startRover();
    // Straight ahead is -X, away from the lander: 1500 mm would end 2500 mm from it.
    command(proto::Drive,
            {{"mode", "straight_distance"}, {"speed_mm_s", 100}, {"distance_mm", 1500}});
    auto r = waitReply(lastId, {proto::Accepted, proto::Refused});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->minor, proto::Refused);
    EXPECT_NE(r->reason.find("tether reach of 2000 mm"), std::string::npos) << r->reason;
    command(proto::Drive,
            {{"mode", "straight_distance"}, {"speed_mm_s", 150}, {"distance_mm", 500}});
    ASSERT_TRUE(waitReply(lastId, {proto::Done}));
    waitReply(999, {}, 1.0);  // at rest
    EXPECT_NEAR(simulatedWorld.truePose()->xMm, -1500, 5);
    EXPECT_NEAR(latestStatus().pose.x_mm, -1500, 5);
    // A fix in the site frame applies as it is.
    const json fix{{"frame", "site"},    {"x_mm", -1480.0}, {"y_mm", 12.0},      {"z_mm", 40.0},
                   {"heading_deg", 179}, {"time_ms", 5},    {"residual_px", 0.4}};
    ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                hub::Delivery::Reliable));
    s = localizedStatus();
    EXPECT_NEAR(s.pose.x_mm, -1480, 1e-6);
    EXPECT_NEAR(mobility::radToDeg(s.pose.heading_rad), 179, 1e-6);
}

// The configuration is refused with an error that names `words`.
void refused(const json& config, const std::string& words) {
    try {
        rosad_mobility::parseMobilityConfig(config);
        ADD_FAILURE() << "accepted " << config.dump();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
}

TEST(MobilityModuleConfig, TheStartPoseIsValidated) {
    refused({{"start_pose", {{"x_mm", -16000}, {"y_mm", 0}, {"heading_deg", 0}}}},
            "beyond the tether reach of 15000 mm");
    refused({{"start_pose", {{"x_mm", -1000}, {"y_mm", 0}}}}, "start_pose needs heading_deg");
    refused({{"start_pose", {{"x_mm", 1e300}, {"y_mm", 0}, {"heading_deg", 0}}}}, "x_mm is 1e+300");
    refused({{"start_pose", {{"x_mm", 0}, {"y_mm", 0}, {"heading_deg", 7200}}}}, "heading_deg");
    refused({{"lander_x_mm", 10}}, "site frame");
    refused({{"start", {{"x_mm", 0}}}}, "start_pose");
    refused({{"localization_max_age_ms", -5}}, "localization_max_age_ms is -5");
    refused({{"arrival_tolerance_mm", 1e300}}, "arrival_tolerance_mm");
    refused({{"can", {{"max_belt_speed_mm_s", 5000}}}}, "3276.7");
    const auto c = rosad_mobility::parseMobilityConfig(
        {{"start_pose", {{"x_mm", -1000}, {"y_mm", 250}, {"heading_deg", 180}}}});
    EXPECT_EQ(c.engine.start.x_mm, -1000);
    EXPECT_EQ(c.simulation.start.y_mm, 250);  // the simulated truth starts there too
    EXPECT_EQ(c.engine.geofence.centre_x_mm, 0.0);
    // The packaged example starts 1 m ahead of the lander, facing away from it.
    std::ifstream example(rosa::testing::sourceDir() / "packaging/rosad.json");
    const auto packaged =
        rosad_mobility::parseMobilityConfig(json::parse(example)["modules"]["mobility"]);
    EXPECT_EQ(packaged.engine.start.x_mm, -1000);
    EXPECT_NEAR(packaged.engine.start.heading_rad, mobility::kPi, 1e-12);
    // The default: at the site origin facing +Y, as before.
    const auto d = rosad_mobility::parseMobilityConfig(json::object());
    EXPECT_EQ(d.engine.start.x_mm, 0.0);
    EXPECT_NEAR(d.engine.start.heading_rad, mobility::kPi / 2, 1e-12);
}

TEST(MobilityModuleConfig, ClearErrors) {
    EXPECT_THROW(rosad_mobility::parseMobilityConfig({{"tether_reach_mm", -1}}),
                 std::invalid_argument);
    try {
        rosad_mobility::parseMobilityConfig({{"parameters", {{"right_slip", 3}}}});
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("right_slip is 3"), std::string::npos);
    }
    try {
        rosad_mobility::parseMobilityConfig({{"watchdog", 3}});
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("unknown key watchdog"), std::string::npos);
    }
    const auto c = rosad_mobility::parseMobilityConfig(
        {{"tether_reach_mm", 12000}, {"watchdog_timeout_ms", 300}});
    EXPECT_EQ(c.engine.geofence.reach_mm, 12000);
    ASSERT_TRUE(c.engine.watchdog_timeout);
    EXPECT_EQ(*c.engine.watchdog_timeout, std::chrono::milliseconds(300));
}

// Issue 22: 1e-300 ms passed the [0, 60000] check and became 0, "off". The value used is
// checked, after conversion; "off" is a word, and no number turns the watchdog off.
TEST(MobilityModuleConfig, DurationsAreCheckedAsUsedAndTheWatchdogIsOffOnlyByTheWord) {
    refused({{"watchdog_timeout_ms", 1e-300}}, "watchdog_timeout_ms is 1e-300 ms (used as 0 ms)");
    refused({{"watchdog_timeout_ms", 0}}, "\"off\" turns the watchdog off");
    refused({{"watchdog_timeout_ms", 99.9994}}, "must be in [100, 60000] ms");
    refused({{"watchdog_timeout_ms", 1e300}}, "watchdog_timeout_ms is 1e+300 ms");
    refused({{"watchdog_timeout_ms", "OFF"}}, "or \"off\"");
    refused({{"watchdog_timeout_ms", false}}, "must be a number");
    refused({{"status_period_ms", 1e-300}}, "status_period_ms is 1e-300 ms (used as 0 ms)");
    refused({{"localization_max_age_ms", 1e-300}}, "localization_max_age_ms is 1e-300 ms");
    refused({{"simulation", {{"counts_per_mm", 1e-300}}}}, "simulation.counts_per_mm");
    refused({{"can", {{"counts_per_mm", 1e-300}}}}, "can.counts_per_mm");
    refused({{"simulation", {{"seed", 0.5}}}}, "whole number");
    refused({{"fix_sources", json::array()}}, "fix_sources");
    refused({{"fix_sources", {"lander-tracker", "lander-tracker"}}}, "twice");
    refused({{"fix_sources", {""}}}, "fix_sources");
    refused({{"fix_gate", {{"sigmas", 1e-300}}}}, "fix_gate.sigmas");
    refused({{"fix_gate", {{"drift", 1}}}}, "unknown key fix_gate.drift");
    const auto off = rosad_mobility::parseMobilityConfig({{"watchdog_timeout_ms", "off"}});
    EXPECT_FALSE(off.engine.watchdog_timeout);
    const auto edge = rosad_mobility::parseMobilityConfig({{"watchdog_timeout_ms", 99.9996}});
    ASSERT_TRUE(edge.engine.watchdog_timeout);
    EXPECT_EQ(*edge.engine.watchdog_timeout, std::chrono::microseconds(100000));
    // The default localizers: the mission's tracker and the LED Tracker window.
    const auto d = rosad_mobility::parseMobilityConfig(json::object());
    EXPECT_EQ(d.fix_sources, (std::vector<std::string>{"lander-tracker", "led-tracker"}));
    ASSERT_TRUE(d.engine.watchdog_timeout);
    EXPECT_EQ(*d.engine.watchdog_timeout, std::chrono::milliseconds(1000));
}

TEST_F(MobilityModuleTest, TheWatchdogOffDrivesOnWithoutKeepAlivesAndSaysSo) {
    start({{"watchdog_timeout_ms", "off"}});
    startRover();
    command(proto::GetConfig, {});
    auto config = waitReply(lastId, {proto::Config});
    ASSERT_TRUE(config);
    EXPECT_EQ(config->body["watchdog_timeout_ms"], "off");
    EXPECT_TRUE(proto::configFromJson(config->body).watchdog_off);
    command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 100}});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    EXPECT_FALSE(waitReply(lastId, {proto::Stopped}, 3.0, /*keepAlive=*/false));
}

// Issue 22: any module could publish a fix and rosad believed it.
TEST_F(MobilityModuleTest, OnlyTheConfiguredLocalizersFixesAreTaken) {
    start(json::object(), nullptr, /*groundSendsFixes=*/false);  // the defaults
    startRover();
    hub::Client tracker(daemon->options("lander-tracker"));
    tracker.connect();
    const json fix{{"frame", "site"}, {"x_mm", 30.0}, {"y_mm", 10.0}, {"z_mm", 0.0}};
    ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                hub::Delivery::Reliable));
    waitReply(999, {}, 0.5);
    auto s = latestStatus();
    EXPECT_EQ(s.position_source, "odometry");
    EXPECT_NEAR(s.pose.x_mm, 0, 1e-6);
    ASSERT_TRUE(tracker.publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                hub::Delivery::Reliable));
    s = localizedStatus();
    EXPECT_EQ(s.position_source, "localization");
    EXPECT_NEAR(s.pose.x_mm, 30, 1e-6);
}

// Issue 22: with a 2 m tether, "drive to the fence, publish a fix at (0, 0)" three times
// took the rover 5.9 m out. Now the fix is refused (it jumps from the odometry by more than
// its uncertainty allows), answered with the reason, and the fence still holds; the
// operator's relocalize takes the next fix as it is.
TEST_F(MobilityModuleTest, AFixThatJumpsFromTheOdometryIsRefusedUntilTheOperatorRelocalizes) {
    start({{"tether_reach_mm", 2000}}, &simulatedWorld);
    startRover();
    for (int leg = 0; leg < 3; ++leg) {
        command(proto::Drive, {{"mode", "straight"}, {"speed_mm_s", 200}});
        const std::uint64_t drive = lastId;
        auto r = waitReply(drive, {proto::Accepted, proto::Refused});
        ASSERT_TRUE(r);
        if (r->minor == proto::Accepted) {
            const auto stopped = waitReply(drive, {proto::Stopped}, 20);
            ASSERT_TRUE(stopped);
            EXPECT_NE(stopped->reason.find("geofence"), std::string::npos) << stopped->reason;
        } else {
            EXPECT_NE(r->reason.find("geofence"), std::string::npos) << r->reason;
        }
        waitReply(999, {}, 1.5);  // at rest
        const json fix{{"frame", "site"}, {"x_mm", 0.0}, {"y_mm", 0.0}, {"z_mm", 0.0}};
        ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                    hub::Delivery::Reliable));
        const auto refusal = waitReply(0, {proto::Refused}, 1.0);
        ASSERT_TRUE(refusal);
        EXPECT_EQ(refusal->command, "localization");
        EXPECT_NE(refusal->reason.find("jumps"), std::string::npos) << refusal->reason;
        EXPECT_NE(refusal->reason.find("relocalize"), std::string::npos) << refusal->reason;
        const auto truth = simulatedWorld.truePose();
        ASSERT_TRUE(truth);
        EXPECT_LT(std::hypot(truth->xMm, truth->yMm), 2000.0) << "leg " << leg;
    }
    EXPECT_EQ(latestStatus().position_source, "odometry");
    // The operator says where it is: the next fix is taken however far it jumps.
    command(proto::Relocalize, {});
    ASSERT_TRUE(waitReply(lastId, {proto::Accepted}));
    const json fix{{"frame", "site"}, {"x_mm", 0.0}, {"y_mm", 0.0}, {"z_mm", 0.0}};
    ASSERT_TRUE(ground->publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                hub::Delivery::Reliable));
    proto::Status s = localizedStatus();
    EXPECT_EQ(s.position_source, "localization");
    EXPECT_NEAR(s.pose.x_mm, 0, 1e-6);
}

// Issue 22: a command with bytes that are not UTF-8 got no refusal at all (the reply's
// dump threw). Every reply survives any byte string in any field.
TEST_F(MobilityModuleTest, ACommandWithBytesThatAreNotUtf8IsStillAnswered) {
    startRover();
    const std::string bad = "\xff\xfe\xc0\x80";
    const std::string payloads[] = {
        R"({"command_id": 77, "mode": ")" + bad + R"("})",
        R"({"command_id": 77, "mode": "straight", ")" + bad + R"(": 1})",
        "{\"command_id\": 77, \"mode\": " + bad,  // malformed
        bad,
    };
    for (const std::string& payload : payloads) {
        replies.clear();
        ASSERT_EQ(
            ground->send("rosad", msg::MobilityCommand, proto::Drive, hub::Message::bytes(payload)),
            hub::SendStatus::Queued);
        // The parser refuses bad UTF-8 and quotes it: the refusal is for command 0.
        const auto r = waitReply(0, {proto::Refused}, 1.0);
        ASSERT_TRUE(r) << "no refusal for " << json(payload).dump(-1, ' ', true);
        EXPECT_FALSE(r->reason.empty());
    }
    // And the status still goes out.
    EXPECT_FALSE(latestStatus().state.empty());
}

}  // namespace
