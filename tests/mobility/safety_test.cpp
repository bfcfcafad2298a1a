// Stop, watchdog, link loss, geofence, parameters while moving, faults.
#include <gtest/gtest.h>

#include <cmath>

#include "rig.h"

using namespace rosa::mobility;
using rosa::mobility::testing::Rig;

namespace {

DriveCommand straight(double v) {
    DriveCommand c;
    c.mode = DriveMode::Straight;
    c.speed_mm_s = v;
    return c;
}

double beltSpeed(Rig& rig) {
    const auto b = rig.drive.beltSpeeds();
    return std::max(std::abs(b.left_mm_s), std::abs(b.right_mm_s));
}

TEST(Stop, EndsTheCommandAndRampsDown) {
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(straight(200), 5).ok);
    rig.run(2);
    ASSERT_NEAR(beltSpeed(rig), 200, 1);
    rig.engine.stop(StopCause::Operator, "stopped by the operator");
    const auto events = rig.run(1);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].command_id, 5u);
    EXPECT_FALSE(events[0].succeeded);
    EXPECT_EQ(events[0].reason, "stopped by the operator");
    EXPECT_EQ(beltSpeed(rig), 0.0);
    EXPECT_EQ(rig.engine.status().state, Engine::State::Idle);
    // 200 mm/s at 400 mm/s^2: 50 mm of braking (plus at most a tick).
    const double y = rig.drive.truePose().y_mm;
    rig.run(1);
    EXPECT_EQ(rig.drive.truePose().y_mm, y);
}

TEST(Watchdog, StopsWhenKeepAlivesStop) {
    EngineConfig config;
    config.watchdog_timeout = std::chrono::milliseconds(500);
    Rig rig(Rig::quietSimulation(), config);
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(3);  // keep-alives flowing: still moving
    EXPECT_EQ(rig.engine.status().state, Engine::State::Moving);
    std::vector<MotionEvent> events = rig.run(0.48, false);
    EXPECT_TRUE(events.empty());
    events = rig.run(0.1, false);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_NE(events[0].reason.find("watchdog"), std::string::npos) << events[0].reason;
    rig.run(1, false);
    EXPECT_EQ(beltSpeed(rig), 0.0);
    EXPECT_NE(rig.engine.status().last_stop_reason.find("watchdog"), std::string::npos);
}

TEST(Watchdog, LinkLossStopsAtOnceAndRefusesMotion) {
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(1);
    rig.engine.linkChanged(true);
    EXPECT_EQ(rig.engine.status().state, Engine::State::Stopping);
    rig.run(1);
    EXPECT_EQ(beltSpeed(rig), 0.0);
    const auto r = rig.engine.drive(straight(100), 2);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("link"), std::string::npos);
    rig.engine.linkChanged(false);
    EXPECT_TRUE(rig.engine.drive(straight(100), 3).ok);
}

TEST(Watchdog, TheMotorControllersStopWithoutCommands) {
    // The simulated AVR controllers stop by themselves when the daemon stops commanding.
    Rig rig;
    rig.drive.setBeltSpeeds({100, 100});
    rig.clock.advance(std::chrono::milliseconds(100));
    EXPECT_NEAR(beltSpeed(rig), 100, 1e-6);
    rig.clock.advance(std::chrono::milliseconds(400));
    EXPECT_EQ(beltSpeed(rig), 0.0);
}

EngineConfig smallFence() {
    EngineConfig c;
    c.geofence.reach_mm = 2000;
    return c;
}

TEST(Geofence, RefusesAPlannedPathBeyondTheReach) {
    Rig rig(Rig::quietSimulation(), smallFence());
    DriveCommand d;
    d.mode = DriveMode::StraightDistance;
    d.speed_mm_s = 100;
    d.distance_mm = 2500;
    auto r = rig.engine.drive(d, 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("beyond the tether reach of 2000 mm"), std::string::npos) << r.reason;
    DriveCommand turn;
    turn.mode = DriveMode::Turn;
    turn.radius_mm = 1200;  // the circle reaches 2400 mm from the lander
    turn.omega_deg_s = -10;
    r = rig.engine.drive(turn, 2);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("geofence"), std::string::npos) << r.reason;
    DriveCommand face;
    face.mode = DriveMode::FacePoint;
    face.x_mm = 3000;
    face.y_mm = 0;
    EXPECT_FALSE(rig.engine.drive(face, 3).ok);
    d.distance_mm = 1500;
    EXPECT_TRUE(rig.engine.drive(d, 4).ok);
}

TEST(Geofence, StopsOpenEndedMotionBeforeTheReach) {
    Rig rig(Rig::quietSimulation(), smallFence());
    ASSERT_TRUE(rig.engine.drive(straight(200), 1).ok);
    const auto events = rig.run(20);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_NE(events[0].reason.find("geofence"), std::string::npos) << events[0].reason;
    const double d = std::hypot(rig.drive.truePose().x_mm, rig.drive.truePose().y_mm);
    // Where the rover may be: the estimate and its uncertainty, 10 % of the distance driven
    // since the last fix (FixGate::drift_fraction), stays inside the fence.
    const auto s = rig.engine.status();
    EXPECT_NEAR(s.position_uncertainty_mm, 0.1 * s.driven_since_fix_mm, 1e-6);
    EXPECT_LE(d + s.position_uncertainty_mm, 2000.0);
    EXPECT_GT(d + s.position_uncertainty_mm, 1900.0);
    EXPECT_GT(d, 1700.0);
    // At the fence: heading out is refused, heading back in is allowed.
    const auto out = rig.engine.drive(straight(100), 2);
    EXPECT_FALSE(out.ok);
    EXPECT_NE(out.reason.find("heads outward"), std::string::npos) << out.reason;
    EXPECT_TRUE(rig.engine.drive(straight(-100), 3).ok);
}

TEST(Geofence, ALocalizationFixBeyondTheReachStopsOutwardMotion) {
    Rig rig(Rig::quietSimulation(), smallFence());
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(0.5);
    Pose far;
    far.y_mm = 2100;
    rig.engine.relocalize();  // 2 m from the estimate: only after the operator's word
    ASSERT_TRUE(rig.engine.positionFix(far, rig.clock.now()).ok);
    const auto events = rig.run(0.1);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_NE(events[0].reason.find("geofence"), std::string::npos);
}

TEST(Parameters, OnlyWhileIdle) {
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(0.5);
    MobilityParameters p;
    p.left_slip = 0.1;
    auto r = rig.engine.setParameters(p);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("only be changed while the rover is idle"), std::string::npos);
    EXPECT_FALSE(rig.engine.setAccelerations({}).ok);
    rig.engine.stop(StopCause::Operator);
    rig.run(1);
    EXPECT_TRUE(rig.engine.setParameters(p).ok);
    p.left_slip = 2;
    r = rig.engine.setParameters(p);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("left_slip is 2"), std::string::npos);
}

TEST(Faults, ADriveFaultStopsAndNeedsAStart) {
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(0.5);
    rig.drive.injectFault("left motor over-current");
    const auto events = rig.run(0.1);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_NE(events[0].reason.find("over-current"), std::string::npos);
    EXPECT_EQ(rig.engine.status().state, Engine::State::Fault);
    const auto r = rig.engine.drive(straight(100), 2);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("fault"), std::string::npos);
    EXPECT_FALSE(rig.engine.activate().ok);  // the fault is still there
}

TEST(Commands, ANewCommandReplacesTheRunningOne) {
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(0.5);
    ASSERT_TRUE(rig.engine.drive(straight(50), 2).ok);
    const auto events = rig.run(0.1);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].command_id, 1u);
    EXPECT_NE(events[0].reason.find("replaced by command 2"), std::string::npos);
}

TEST(Commands, JsonRoundTripAndErrors) {
    const auto c = driveCommandFromJson(
        {{"mode", "face"}, {"x_mm", 1}, {"y_mm", 2}, {"tail_first", true}, {"radius_mm", 300}});
    EXPECT_EQ(c.mode, DriveMode::FacePoint);
    EXPECT_TRUE(c.tail_first);
    EXPECT_EQ(*c.face_radius_mm, 300);
    EXPECT_EQ(c.speed_mm_s, DriveCommand::kDefaultCruise_mm_s);
    const auto back = driveCommandFromJson(toJson(c));
    EXPECT_EQ(toJson(back), toJson(c));
    EXPECT_THROW(driveCommandFromJson({{"mode", "warp"}}), InvalidCommand);
    EXPECT_THROW(driveCommandFromJson({{"mode", "turn"}, {"radius_mm", 1}}), InvalidCommand);
    EXPECT_THROW(driveCommandFromJson({{"mode", "basic"}, {"left_mm_s", "x"}, {"right_mm_s", 1}}),
                 InvalidCommand);
}

}  // namespace
