#include <gtest/gtest.h>

#include "rosa/mobility/drive_modes.h"
#include "rosa/mobility/odometry.h"

using namespace rosa::mobility;

namespace {

// Figure 23's rover: CG 175 mm from the left track, 165 mm from the right.
const MobilityParameters kRover{};

struct TurnCase {
    double radius_mm;
    double omega_deg_s;
    double left_mm_s;  // expected ground track speeds
    double right_mm_s;
    double forward_mm_s;
    const char* meaning;
};

// v = -w R; vL = v - w dL; vR = v + w dR, w in rad/s.
class TurnTable : public ::testing::TestWithParam<TurnCase> {};

TEST_P(TurnTable, TrackSpeedsFollowFigure20Signs) {
    const auto c = GetParam();
    const Kinematics k(kRover);
    const TrackSpeeds t = k.tracksForTurn(c.radius_mm, degToRad(c.omega_deg_s));
    EXPECT_NEAR(t.left_mm_s, c.left_mm_s, 1e-6) << c.meaning;
    EXPECT_NEAR(t.right_mm_s, c.right_mm_s, 1e-6) << c.meaning;
    const BodyVelocity b = k.bodyFor(t);
    EXPECT_NEAR(b.forward_mm_s, c.forward_mm_s, 1e-6) << c.meaning;
    EXPECT_NEAR(radToDeg(b.omega_rad_s), c.omega_deg_s, 1e-9) << c.meaning;
}

constexpr double w = kPi / 180.0 * 10.0;  // 10 deg/s in rad/s
INSTANTIATE_TEST_SUITE_P(
    Figure20, TurnTable,
    ::testing::Values(
        // R > 0 (centre right), w < 0 (clockwise): forward, turning right.
        TurnCase{1000, -10, 1000 * w + 175 * w, 1000 * w - 165 * w, 1000 * w,
                 "R+ w-: forward right turn"},
        // R < 0 (centre left), w > 0 (counter-clockwise): forward, turning left.
        TurnCase{-1000, 10, 1000 * w - 175 * w, 1000 * w + 165 * w, 1000 * w,
                 "R- w+: forward left turn"},
        // R > 0, w > 0: the same right-hand circle, driven backward.
        TurnCase{1000, 10, -1000 * w - 175 * w, -1000 * w + 165 * w, -1000 * w,
                 "R+ w+: backward on the right circle"},
        // R < 0, w < 0: the left-hand circle backward.
        TurnCase{-1000, -10, -1000 * w + 175 * w, -1000 * w - 165 * w, -1000 * w,
                 "R- w-: backward on the left circle"},
        // R = 0: turn on the spot about the CG (off the midline: the tracks differ).
        TurnCase{0, 10, -175 * w, 165 * w, 0, "R 0 w+: spin counter-clockwise"},
        TurnCase{0, -10, 175 * w, -165 * w, 0, "R 0 w-: spin clockwise"},
        // R = dR: the right track stands still.
        TurnCase{165, -10, 340 * w, 0, 165 * w, "R = dR: right track still"}));

TEST(Kinematics, BodyFromTracksWeightsTheOffsetCentreOfMass) {
    const Kinematics k(kRover);
    // Only the left track runs: the CG (nearer the right track) moves at 165/340 of it.
    const BodyVelocity b = k.bodyFor({100, 0});
    EXPECT_NEAR(b.forward_mm_s, 100.0 * 165 / 340, 1e-9);
    EXPECT_NEAR(b.omega_rad_s, -100.0 / 340, 1e-12);  // clockwise
    const TrackSpeeds back = k.tracksFor(b);
    EXPECT_NEAR(back.left_mm_s, 100, 1e-9);
    EXPECT_NEAR(back.right_mm_s, 0, 1e-9);
}

TEST(Kinematics, SlipNeedsFasterBelts) {
    MobilityParameters p;
    p.left_slip = 0.2;
    p.right_slip = 0.5;
    const Kinematics k(p);
    const TrackSpeeds belt = k.beltForGround({80, 50});
    EXPECT_NEAR(belt.left_mm_s, 100, 1e-9);
    EXPECT_NEAR(belt.right_mm_s, 100, 1e-9);
    const TrackSpeeds ground = k.groundForBelt(belt);
    EXPECT_NEAR(ground.left_mm_s, 80, 1e-9);
    EXPECT_NEAR(ground.right_mm_s, 50, 1e-9);
}

TEST(Kinematics, ToleranceRules) {
    const Kinematics k(kRover);
    EXPECT_TRUE(k.isStraight(2e6));   // curvature 5e-7 < 1e-6
    EXPECT_FALSE(k.isStraight(5e5));  // 2e-6
    EXPECT_TRUE(k.isStraight(-2e6));
    EXPECT_FALSE(k.isStraight(0.0));  // a spin, not a straight line
    EXPECT_TRUE(k.isZeroAngle(degToRad(0.04)));
    EXPECT_FALSE(k.isZeroAngle(degToRad(0.06)));
}

TEST(Kinematics, IntegrateArcMatchesTheCircle) {
    // Quarter circle of radius 1000 to the right, starting at the origin heading +Y.
    Pose p;
    for (int i = 0; i < 100; ++i)
        p = integrateArc(p, 1000 * kPi / 2 / 100, -kPi / 2 / 100);
    EXPECT_NEAR(p.x_mm, 1000, 1e-6);
    EXPECT_NEAR(p.y_mm, 1000, 1e-6);
    EXPECT_NEAR(p.heading_rad, 0, 1e-9);
}

TEST(Parameters, Figure23Defaults) {
    const MobilityParameters p;
    EXPECT_EQ(p.track_baseline_mm, 340.0);
    EXPECT_EQ(p.cm_to_left_track_mm, 175.0);
    EXPECT_EQ(p.cm_to_right_track_mm, 165.0);
    EXPECT_EQ(p.left_slip, 0.0);
    EXPECT_EQ(p.right_slip, 0.0);
    EXPECT_EQ(p.zero_angle_tolerance_deg, 0.05);
    EXPECT_EQ(p.infinite_radius_tolerance, 0.000001);
    EXPECT_EQ(p.minimum_turn_radius_mm, 0.0);
    EXPECT_EQ(p.speed_samples, 5);
    EXPECT_NO_THROW(p.validate());
}

void expectInvalid(const nlohmann::json& change, const std::string& words) {
    try {
        parametersFromJson(change);
        FAIL() << "accepted " << change.dump();
    } catch (const InvalidParameter& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
}

TEST(Parameters, ClearErrors) {
    expectInvalid({{"left_slip", 1.2}}, "left_slip is 1.2");
    expectInvalid({{"right_slip", -0.1}}, "right_slip is -0.1");
    expectInvalid({{"left_slip", 1.0}}, "no grip");
    expectInvalid({{"track_baseline_mm", -340},
                   {"cm_to_left_track_mm", -175},
                   {"cm_to_right_track_mm", -165}},
                  "track baseline must be positive");
    expectInvalid({{"cm_to_left_track_mm", 170}}, "must equal the track baseline");
    expectInvalid({{"speed_samples", 0}}, "speed_samples");
    expectInvalid({{"speed_samples", 2.5}}, "whole number");
    expectInvalid({{"minimum_turn_radius_mm", -1}}, "minimum_turn_radius_mm");
    expectInvalid({{"turbo", 1}}, "unknown field turbo");
    expectInvalid({{"left_slip", "high"}}, "must be a number");
    const auto p = parametersFromJson({{"left_slip", 0.25}});
    EXPECT_EQ(p.left_slip, 0.25);
    EXPECT_EQ(p.cm_to_left_track_mm, 175.0);  // untouched fields keep their values
}

TEST(Accelerations, ValidatedWithUnits) {
    EXPECT_NO_THROW(AccelerationSettings{}.validate());
    try {
        accelerationsFromJson({{"left_acceleration_mm_s2", 0}});
        FAIL();
    } catch (const InvalidParameter& e) {
        EXPECT_NE(std::string(e.what()).find("mm/s^2"), std::string::npos);
    }
    EXPECT_THROW(accelerationsFromJson({{"right_deceleration_mm_s2", 5000}}), InvalidParameter);
}

TEST(SpeedRamp, LimitsAndSynchronisesTheTracks) {
    AccelerationSettings a;  // 200 up, 400 down
    SpeedRamp ramp(a);
    TrackSpeeds s = ramp.step({100, 50}, 0.1);
    // The left track needs 0.5 s at 200 mm/s^2; the right one is stretched to match.
    EXPECT_NEAR(s.left_mm_s, 20, 1e-9);
    EXPECT_NEAR(s.right_mm_s, 10, 1e-9);
    for (int i = 0; i < 10; ++i)
        s = ramp.step({100, 50}, 0.1);
    EXPECT_NEAR(s.left_mm_s, 100, 1e-9);
    s = ramp.step({0, 0}, 0.1);  // decelerating at 400 mm/s^2
    EXPECT_NEAR(s.left_mm_s, 60, 1e-9);
    EXPECT_NEAR(s.right_mm_s, 30, 1e-9);
    EXPECT_NEAR(ramp.stoppingDistance(100), 12.5, 1e-9);
}

TEST(SpeedAverage, OverTheConfiguredSamples) {
    SpeedAverage avg(3);
    for (double v : {10.0, 20.0, 30.0, 40.0})
        avg.add(v);
    EXPECT_DOUBLE_EQ(avg.value(), 30.0);
    avg.setSamples(1);
    EXPECT_DOUBLE_EQ(avg.value(), 40.0);
}

}  // namespace
