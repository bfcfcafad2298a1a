// Inputs that must not defeat a safety rule: absurd fixes, rates and speeds, poses and
// parameters out of range; the ramp never wedges (issue 11). docs/safety.md lists the limits.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rig.h"
#include "rosa/mobility/protocol.h"

using namespace rosa::mobility;
using rosa::mobility::testing::Rig;
using rosa::mobility::testing::straight;
using rosa::mobility::testing::straightDistance;

namespace {

EngineConfig smallFence() {
    EngineConfig c;
    c.geofence.reach_mm = 2000;
    return c;
}

DriveCommand turn(double radius, double omega) {
    DriveCommand c;
    c.mode = DriveMode::Turn;
    c.radius_mm = radius;
    c.omega_deg_s = omega;
    return c;
}

bool finite(const Pose& p) {
    return std::isfinite(p.x_mm) && std::isfinite(p.y_mm) && std::isfinite(p.heading_rad);
}

TEST(Limits, AnAbsurdFixIsRefusedAndTheGeofenceStillHolds) {
    Rig rig(Rig::quietSimulation(), smallFence());
    EXPECT_FALSE(rig.engine.drive(straightDistance(100, 2500), 1).ok);
    for (double x : {-1e308, 1e308, 100001.0, -std::numeric_limits<double>::infinity()}) {
        Pose absurd;
        absurd.x_mm = x;
        const auto r = rig.engine.positionFix(absurd, rig.clock.now());
        EXPECT_FALSE(r.ok) << x;
        EXPECT_NE(r.reason.find("100000 mm"), std::string::npos) << r.reason;
        rig.run(0.1);
        EXPECT_TRUE(finite(rig.engine.status().pose));
        EXPECT_EQ(rig.engine.status().position_source, "odometry");
        const auto d = rig.engine.drive(straightDistance(100, 2500), 2);
        EXPECT_FALSE(d.ok) << "the geofence let a drive through after a fix at x = " << x;
        EXPECT_NE(d.reason.find("geofence"), std::string::npos) << d.reason;
    }
    Pose badHeading;
    badHeading.heading_rad = 1e300;
    EXPECT_FALSE(rig.engine.positionFix(badHeading, rig.clock.now()).ok);
    // A sane fix is still taken, with or without a heading (500 mm from the estimate: after
    // a relocalize).
    rig.engine.relocalize();
    EXPECT_TRUE(rig.engine.positionFix(-300.0, 400.0, std::nullopt, rig.clock.now()).ok);
    EXPECT_NEAR(rig.engine.status().pose.x_mm, -300.0, 1e-9);
    EXPECT_NEAR(rig.engine.status().pose.heading_rad, kPi / 2, 1e-9);  // kept from before
    EXPECT_EQ(rig.engine.status().position_source, "localization");
}

TEST(Limits, AHugeTurnRateIsRefusedAndNothingWedges) {
    for (double radius : {0.0, 500.0, -175.0, 1200.0}) {
        Rig rig;
        const auto r = rig.engine.drive(turn(radius, 1e308), 1);
        EXPECT_FALSE(r.ok) << "radius " << radius;
        EXPECT_NE(r.reason.find("omega_deg_s"), std::string::npos) << r.reason;
        rig.run(1);
        EXPECT_TRUE(finite(rig.engine.status().pose));
        EXPECT_LT(std::hypot(rig.drive.truePose().x_mm, rig.drive.truePose().y_mm), 1.0);
        rig.engine.stop(StopCause::Operator);
        rig.run(1);
        EXPECT_EQ(rig.engine.status().state, Engine::State::Idle);
        // The same rover still turns when asked sanely.
        EXPECT_TRUE(rig.engine.drive(turn(radius + 300, 10), 2).ok);
    }
    EXPECT_THROW(
        driveCommandFromJson({{"mode", "turn"}, {"radius_mm", 500}, {"omega_deg_s", 1e308}}),
        InvalidCommand);
}

TEST(Limits, ADriveThatWouldNotMoveIsRefused) {
    Rig rig;
    DriveCommand c;
    c.mode = DriveMode::Straight;
    for (double v : {0.0, 0.5, -0.2}) {
        c.speed_mm_s = v;
        const auto r = rig.engine.drive(c, 1);
        EXPECT_FALSE(r.ok) << v;
        EXPECT_NE(r.reason.find("1 mm/s"), std::string::npos) << r.reason;
    }
    c.mode = DriveMode::Basic;
    c.left_mm_s = 0;
    c.right_mm_s = 0;
    EXPECT_FALSE(rig.engine.drive(c, 2).ok);
    c.left_mm_s = 50;  // one track still is fine: a pivot about the other
    EXPECT_TRUE(rig.engine.drive(c, 3).ok);
    rig.engine.stop(StopCause::Operator);
    rig.run(1);
    EXPECT_FALSE(rig.engine.drive(turn(0, 0.001), 4).ok);  // tracks far below 1 mm/s
    EXPECT_EQ(rig.engine.status().state, Engine::State::Idle);
}

TEST(Limits, CommandFieldsOutOfRangeAreRefusedNamingTheField) {
    Rig rig;
    auto refused = [&](const DriveCommand& c, const std::string& field) {
        const auto r = rig.engine.drive(c, 9);
        EXPECT_FALSE(r.ok) << field;
        EXPECT_NE(r.reason.find(field), std::string::npos) << r.reason;
    };
    refused(straightDistance(100, 1e9), "distance_mm");
    refused(straightDistance(1e9, 100), "speed_mm_s");
    refused(turn(1e12, 10), "radius_mm");  // beyond 1e8 mm
    DriveCommand a;
    a.mode = DriveMode::TurnAngle;
    a.radius_mm = 0;
    a.omega_deg_s = 10;
    a.angle_deg = 1e6;
    refused(a, "angle_deg");
    DriveCommand to;
    to.mode = DriveMode::ArcTo;
    to.x_mm = -1e300;
    to.y_mm = 100;
    refused(to, "x_mm");
    to.mode = DriveMode::FacePoint;
    to.x_mm = 100;
    to.face_radius_mm = 1e300;
    refused(to, "radius_mm");
    EXPECT_THROW(driveCommandFromJson({{"mode", "straight"}, {"speed_mm_s", 1e300}}),
                 InvalidCommand);
}

TEST(Limits, PosesAndSettingsOutOfRangeAreRefused) {
    Rig rig;
    Pose far;
    far.x_mm = 1e9;
    auto r = rig.engine.setPose(far);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("100000 mm"), std::string::npos) << r.reason;
    AccelerationSettings slow;
    slow.left_deceleration_mm_s2 = 1e-300;  // a stop that would take for ever
    r = rig.engine.setAccelerations(slow);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("left_deceleration_mm_s2"), std::string::npos) << r.reason;
    MobilityParameters wide;
    wide.track_baseline_mm = 1e300;
    wide.cm_to_left_track_mm = 5e299;
    wide.cm_to_right_track_mm = 5e299;
    EXPECT_FALSE(rig.engine.setParameters(wide).ok);
    EngineConfig config;
    config.start.x_mm = std::nan("");
    EXPECT_THROW(Rig(Rig::quietSimulation(), config), InvalidParameter);
    config = {};
    config.limits.arrival_tolerance_mm = 1e300;
    EXPECT_THROW(Rig(Rig::quietSimulation(), config), InvalidParameter);
}

TEST(Limits, TheRampNeverWedges) {
    AccelerationSettings a;
    SpeedRamp ramp(a);
    const double nan = std::nan("");
    ramp.step({100, 100}, 1.0);
    const TrackSpeeds s = ramp.step({nan, std::numeric_limits<double>::infinity()}, 0.02);
    EXPECT_TRUE(std::isfinite(s.left_mm_s) && std::isfinite(s.right_mm_s));
    EXPECT_LE(std::abs(s.left_mm_s), 100.0);  // a target it cannot use is taken as a stop
    for (int i = 0; i < 100; ++i)
        ramp.step({}, 0.02);
    EXPECT_EQ(ramp.current().left_mm_s, 0.0);
    EXPECT_EQ(ramp.current().right_mm_s, 0.0);
}

}  // namespace

namespace {

using rosa::mobility::protocol::localizationFromJson;

TEST(LocalizationFix, TheSiteFormAndTheOlderOnes) {
    const auto site = localizationFromJson({{"frame", "site"},
                                            {"x_mm", -3000.5},
                                            {"y_mm", 240},
                                            {"z_mm", 118},
                                            {"heading_deg", 190},
                                            {"time_ms", 1765771234567.0},
                                            {"residual_px", 0.42}});
    EXPECT_EQ(site.x_mm, -3000.5);
    EXPECT_EQ(site.y_mm, 240);
    EXPECT_EQ(*site.z_mm, 118);
    EXPECT_NEAR(radToDeg(*site.heading_rad), -170, 1e-9);  // wrapped
    EXPECT_EQ(*site.residual_px, 0.42);
    const auto oneLed =
        localizationFromJson({{"frame", "site"}, {"x_mm", 1}, {"y_mm", 2}, {"z_mm", 3}});
    EXPECT_FALSE(oneLed.heading_rad);
    const auto old = localizationFromJson({{"x_mm", 1}, {"y_mm", 2}, {"heading_deg", 90}});
    EXPECT_NEAR(*old.heading_rad, kPi / 2, 1e-12);
    const auto localize =
        localizationFromJson({{"rover", {{"base_mm", {-2000, 10, 50}}, {"heading_deg", 45}}}});
    EXPECT_EQ(localize.x_mm, -2000);
    EXPECT_EQ(*localize.z_mm, 50);
}

TEST(LocalizationFix, RefusalsNameTheField) {
    auto refused = [](const nlohmann::json& j, const std::string& words) {
        try {
            localizationFromJson(j);
            ADD_FAILURE() << "accepted " << j.dump();
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
    };
    refused({{"frame", "site"}, {"x_mm", -1e308}, {"y_mm", 0}}, "x_mm is -1e+308");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 100001}}, "y_mm");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 0}, {"z_mm", -2e5}}, "z_mm");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 0}, {"heading_deg", 400}}, "heading_deg");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 0}, {"residual_px", 5000}}, "residual_px");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 0}, {"residual_px", -1}}, "residual_px");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 0}, {"time_ms", -1}}, "time_ms");
    refused({{"frame", "site"}, {"x_mm", 0}, {"y_mm", 0}, {"inclination_deg", 1e300}},
            "inclination_deg");
    refused({{"frame", "rover"}, {"x_mm", 0}, {"y_mm", 0}}, "only \"site\"");
    refused({{"frame", "site"}, {"y_mm", 0}}, "needs x_mm");
    refused({{"frame", "site"}, {"x_mm", "1"}, {"y_mm", 0}}, "x_mm must be a number");
    refused({{"rover", {{"base_mm", {0, 0}}}}}, "base_mm");
    refused(nlohmann::json::array(), "JSON object");
}

}  // namespace

namespace {

// The simulated tracks behind two faults a real drive can have: encoder counts that jump
// (a glitch on the bus), and motors that keep the last speed whatever they are told.
class FaultyTracks final : public TrackDrive {
  public:
    explicit FaultyTracks(SimulatedTrackDrive& tracks) : tracks_(tracks) {}
    void setBeltSpeeds(TrackSpeeds belt) override {
        if (!runaway || (belt.left_mm_s != 0.0 || belt.right_mm_s != 0.0))
            last_ = belt;
        tracks_.setBeltSpeeds(runaway ? last_ : belt);
    }
    void stop() override { setBeltSpeeds({}); }
    EncoderReading readEncoders() override {
        EncoderReading r = tracks_.readEncoders();
        r.left_counts += jump;
        return r;
    }
    std::string fault() const override { return tracks_.fault(); }
    TrackDriveInfo info() const override { return tracks_.info(); }

    std::int64_t jump = 0;
    bool runaway = false;

  private:
    SimulatedTrackDrive& tracks_;
    TrackSpeeds last_;
};

struct FaultyRig {
    FaultyRig() : tracks(clock, Rig::quietSimulation()), faulty(tracks), engine(faulty, clock, {}) {
        engine.activate();
    }
    void run(double seconds) {
        for (double t = 0; t < seconds; t += 0.02) {
            clock.advance(std::chrono::milliseconds(20));
            engine.keepAlive();
            engine.tick();
        }
    }
    rosa::ManualClock clock;
    SimulatedTrackDrive tracks;
    FaultyTracks faulty;
    Engine engine;
};

TEST(Limits, AnEncoderJumpIsAFaultNotAMotion) {
    FaultyRig rig;
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(1);
    rig.faulty.jump = 20 * 100000;  // 100 m of belt in one tick
    rig.run(0.1);
    const auto s = rig.engine.status();
    EXPECT_EQ(s.state, Engine::State::Fault);
    EXPECT_NE(s.fault.find("encoders jumped"), std::string::npos) << s.fault;
    // The pose did not take the jump.
    EXPECT_LT(std::abs(s.pose.y_mm - rig.tracks.truePose().y_mm), 20.0);
    // Once the drives are well again, start clears it and the new counts are the reference.
    EXPECT_TRUE(rig.engine.activate().ok);
    rig.run(1);
    EXPECT_EQ(rig.engine.status().state, Engine::State::Idle);
}

TEST(Limits, TracksThatDoNotStopAreAFaultNotStoppingForGood) {
    FaultyRig rig;
    ASSERT_TRUE(rig.engine.drive(straight(100), 1).ok);
    rig.run(1);
    rig.faulty.runaway = true;
    rig.engine.stop(StopCause::Operator);
    rig.run(3);
    EXPECT_EQ(rig.engine.status().state, Engine::State::Stopping);
    rig.run(3);
    const auto s = rig.engine.status();
    EXPECT_EQ(s.state, Engine::State::Fault);
    EXPECT_NE(s.fault.find("still move"), std::string::npos) << s.fault;
}

}  // namespace
