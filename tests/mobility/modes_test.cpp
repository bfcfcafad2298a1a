// The seven drive modes on the simulated tracks (ManualClock: no sleeping).
#include <gtest/gtest.h>

#include <deque>

#include <cmath>

#include "rig.h"

using namespace rosa::mobility;
using rosa::mobility::testing::Rig;

namespace {

double distance(const Pose& a, double x, double y) {
    return std::hypot(a.x_mm - x, a.y_mm - y);
}

DriveCommand basic(double l, double r) {
    DriveCommand c;
    c.mode = DriveMode::Basic;
    c.left_mm_s = l;
    c.right_mm_s = r;
    return c;
}

struct BasicCase {
    double left, right;
    int forwardSign;  // sign of the motion along the start heading
    int turnSign;     // sign of the heading change (CCW +)
};

class BasicDrive : public ::testing::TestWithParam<BasicCase> {};

TEST_P(BasicDrive, DirectionAndTurnFollowTheTrackSpeeds) {
    const auto c = GetParam();
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(basic(c.left, c.right), 1).ok);
    rig.run(2.0);
    const Pose p = rig.drive.truePose();
    const double forward = p.y_mm;  // start heading is +Y
    const double turned = wrapAngle(p.heading_rad - kPi / 2);
    auto sign = [](double v) { return std::abs(v) < 1e-3 ? 0 : (v > 0 ? 1 : -1); };
    EXPECT_EQ(sign(forward), c.forwardSign) << forward;
    EXPECT_EQ(sign(turned), c.turnSign) << turned;
}

INSTANTIATE_TEST_SUITE_P(Signs, BasicDrive,
                         ::testing::Values(BasicCase{100, 100, 1, 0}, BasicCase{-100, -100, -1, 0},
                                           BasicCase{100, 50, 1, -1},  // right faster left: CW
                                           BasicCase{50, 100, 1, 1}, BasicCase{-50, 50, 1, 1},
                                           BasicCase{50, -50, -1, -1}));
// (-50, 50): the CG is 175 mm from the left track, 165 from the right, so a symmetric spin
// still moves it: v = (vL dR + vR dL) / B = (-50*165 + 50*175)/340 > 0.

TEST(StraightDistance, StopsAtTheDistanceBothWays) {
    for (double speed : {150.0, -80.0}) {
        Rig rig;
        DriveCommand c;
        c.mode = DriveMode::StraightDistance;
        c.speed_mm_s = speed;
        c.distance_mm = -1000;  // the absolute value counts; the speed gives the direction
        ASSERT_TRUE(rig.engine.drive(c, 7).ok);
        const auto end = rig.runToEnd(7);
        ASSERT_TRUE(end);
        EXPECT_TRUE(end->succeeded) << end->reason;
        const Pose p = rig.drive.truePose();
        EXPECT_NEAR(p.y_mm, speed > 0 ? 1000 : -1000, 3.0) << "speed " << speed;
        EXPECT_NEAR(p.x_mm, 0, 0.5);
    }
}

TEST(Turn, FollowsTheCircleOfTheGivenRadius) {
    Rig rig;
    DriveCommand c;
    c.mode = DriveMode::Turn;
    c.radius_mm = 800;    // centre on the right: (800, 0)
    c.omega_deg_s = -15;  // clockwise: forward
    ASSERT_TRUE(rig.engine.drive(c, 1).ok);
    double worst = 0;
    rig.run(30, true, [&] {
        const Pose p = rig.drive.truePose();
        if (rig.clock.now().time_since_epoch() > std::chrono::seconds(2))
            worst = std::max(worst, std::abs(distance(p, 800, 0) - 800));
    });
    EXPECT_LT(worst, 2.0);
    EXPECT_EQ(rig.engine.status().state, Engine::State::Moving);
}

struct TurnAngleCase {
    double radius, omega, angle;
};
class TurnAngle : public ::testing::TestWithParam<TurnAngleCase> {};

TEST_P(TurnAngle, StopsAfterTheAbsoluteAngle) {
    const auto c = GetParam();
    Rig rig;
    DriveCommand d;
    d.mode = DriveMode::TurnAngle;
    d.radius_mm = c.radius;
    d.omega_deg_s = c.omega;
    d.angle_deg = c.angle;
    ASSERT_TRUE(rig.engine.drive(d, 3).ok);
    const auto end = rig.runToEnd(3);
    ASSERT_TRUE(end);
    EXPECT_TRUE(end->succeeded);
    const double turned = radToDeg(wrapAngle(rig.drive.truePose().heading_rad - kPi / 2));
    const double expected = (c.omega > 0 ? 1 : -1) * std::abs(c.angle);
    EXPECT_NEAR(radToDeg(wrapAngle(degToRad(turned - expected))), 0.0, 0.3) << turned;
    // On the circle around (R, 0).
    EXPECT_NEAR(distance(rig.drive.truePose(), c.radius, 0), std::abs(c.radius), 2.0);
}

INSTANTIATE_TEST_SUITE_P(Signs, TurnAngle,
                         ::testing::Values(TurnAngleCase{500, -20, 90}, TurnAngleCase{500, 20, -90},
                                           TurnAngleCase{-500, 20, 45},
                                           TurnAngleCase{-500, -20, 120},
                                           TurnAngleCase{0, 30, 180}));

TEST(TurnAngle, ZeroAngleEndsAtOnce) {
    Rig rig;
    DriveCommand d;
    d.mode = DriveMode::TurnAngle;
    d.radius_mm = 500;
    d.omega_deg_s = 10;
    d.angle_deg = 0.01;  // below the zero angle tolerance
    ASSERT_TRUE(rig.engine.drive(d, 3).ok);
    const auto end = rig.runToEnd(3, 1.0);
    ASSERT_TRUE(end);
    EXPECT_LT(distance(rig.drive.truePose(), 0, 0), 1.0);
}

TEST(Refusals, SayWhy) {
    Rig rig;
    DriveCommand d;
    d.mode = DriveMode::Turn;
    d.radius_mm = 3e6;  // curvature below 1e-6
    d.omega_deg_s = 1;
    auto r = rig.engine.drive(d, 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("effectively infinite"), std::string::npos) << r.reason;
    d.radius_mm = 1000;
    d.omega_deg_s = 40;  // 700 mm/s on the tracks
    r = rig.engine.drive(d, 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("beyond the limit"), std::string::npos) << r.reason;
    r = rig.engine.drive(basic(500, 0), 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("beyond the limit"), std::string::npos) << r.reason;
}

TEST(Refusals, NotStarted) {
    rosa::ManualClock clock;
    SimulatedTrackDrive drive(clock, Rig::quietSimulation());
    Engine engine(drive, clock, {});
    const auto r = engine.drive(basic(10, 10), 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("not started"), std::string::npos);
}

struct Target {
    double x, y;
};

class ArcTo : public ::testing::TestWithParam<Target> {};

// Tolerance of modes 6 and 7: the arrival tolerance, 20 mm (MotionLimits default).
TEST_P(ArcTo, ReachesTheTargetAlongAnArc) {
    const auto t = GetParam();
    SimulationConfig sim;  // 1 % speed noise
    sim.seed = 7;
    Rig rig(sim);
    DriveCommand d;
    d.mode = DriveMode::ArcTo;
    d.x_mm = t.x;
    d.y_mm = t.y;
    d.speed_mm_s = 150;
    ASSERT_TRUE(rig.engine.drive(d, 6).ok);
    EXPECT_TRUE(rig.engine.status().target);
    const auto end = rig.runToEnd(6);
    ASSERT_TRUE(end);
    EXPECT_TRUE(end->succeeded) << end->reason;
    EXPECT_LT(distance(rig.drive.truePose(), t.x, t.y), 20.0);
}

INSTANTIATE_TEST_SUITE_P(Targets, ArcTo,
                         ::testing::Values(Target{1000, 2000}, Target{-1500, 1000}, Target{0, 1500},
                                           Target{800, -300}, Target{-2000, -500}));

TEST(ArcTo, RefusedBelowTheMinimumRadius) {
    Rig rig;
    MobilityParameters p;
    p.minimum_turn_radius_mm = 1000;
    ASSERT_TRUE(rig.engine.setParameters(p).ok);
    DriveCommand d;
    d.mode = DriveMode::ArcTo;
    d.speed_mm_s = 100;
    d.x_mm = 500;  // R = (500^2 + 500^2) / 1000 = 500 mm
    d.y_mm = 500;
    const auto r = rig.engine.drive(d, 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("below the minimum turn radius"), std::string::npos) << r.reason;
    d.y_mm = -2000;
    d.x_mm = 0;
    const auto behind = rig.engine.drive(d, 1);
    EXPECT_FALSE(behind.ok);
    EXPECT_NE(behind.reason.find("straight behind"), std::string::npos) << behind.reason;
}

struct FaceCase {
    double x, y;
    std::optional<double> radius;
    bool tailFirst;
};
class FacePoint : public ::testing::TestWithParam<FaceCase> {};

TEST_P(FacePoint, ReachesTheTargetFacingIt) {
    const auto c = GetParam();
    SimulationConfig sim;
    sim.seed = 11;
    Rig rig(sim);
    DriveCommand d;
    d.mode = DriveMode::FacePoint;
    d.x_mm = c.x;
    d.y_mm = c.y;
    d.face_radius_mm = c.radius;
    d.tail_first = c.tailFirst;
    d.speed_mm_s = 150;
    d.omega_deg_s = 20;
    ASSERT_TRUE(rig.engine.drive(d, 7).ok);
    const auto end = rig.runToEnd(7);
    ASSERT_TRUE(end);
    EXPECT_TRUE(end->succeeded) << end->reason;
    const Pose p = rig.drive.truePose();
    EXPECT_LT(distance(p, c.x, c.y), 20.0);
}

INSTANTIATE_TEST_SUITE_P(Targets, FacePoint,
                         ::testing::Values(FaceCase{2000, 0, std::nullopt, false},
                                           FaceCase{-1000, -1000, std::nullopt, false},
                                           FaceCase{1500, 1500, 300.0, false},
                                           FaceCase{0, -2000, std::nullopt, true},
                                           FaceCase{-1500, 500, 400.0, true}));

TEST(FacePoint, TailFirstDrivesBackward) {
    Rig rig;
    DriveCommand d;
    d.mode = DriveMode::FacePoint;
    d.x_mm = 0;
    d.y_mm = -1500;  // behind: no turn needed, straight back
    d.tail_first = true;
    d.speed_mm_s = 100;
    d.omega_deg_s = 20;
    ASSERT_TRUE(rig.engine.drive(d, 1).ok);
    ASSERT_TRUE(rig.runToEnd(1));
    EXPECT_NEAR(radToDeg(rig.drive.truePose().heading_rad), 90, 0.5);  // never turned
    EXPECT_NEAR(rig.drive.truePose().y_mm, -1500, 20);
}

TEST(FacePoint, TargetInsideTheTurningCircleIsRefused) {
    Rig rig;
    DriveCommand d;
    d.mode = DriveMode::FacePoint;
    d.x_mm = 600;  // right, 600 mm abeam: inside the right-hand circle of radius 1000
    d.y_mm = 200;
    d.face_radius_mm = 1000;
    d.speed_mm_s = 100;
    d.omega_deg_s = 20;
    const auto r = rig.engine.drive(d, 1);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("inside its circle"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("at most 333 mm"), std::string::npos) << r.reason;
}

// Closing the loop: the true slip is not the one in the parameters. Odometry alone misses;
// with fixes from the lander's localization the rover gets there.
TEST(ClosedLoop, LocalizationFixesCorrectUnmodelledSlip) {
    SimulationConfig sim;
    sim.truth.left_slip = 0.15;
    sim.truth.right_slip = 0.05;
    sim.seed = 3;
    const Target t{1500, 3000};
    auto attempt = [&](bool withFixes) {
        Rig rig(sim);
        DriveCommand d;
        d.mode = DriveMode::ArcTo;
        d.x_mm = t.x;
        d.y_mm = t.y;
        d.speed_mm_s = 150;
        EXPECT_TRUE(rig.engine.drive(d, 1).ok);
        int tick = 0;
        std::deque<std::pair<rosa::TimePoint, Pose>> truth;  // where the rover really was
        rig.runToEnd(1, 300, [&] {
            truth.emplace_back(rig.clock.now(), rig.drive.truePose());
            // A fix every 0.5 s, 200 ms old (the truth of then: the engine carries it
            // forward by its odometry since), with 3 mm / 0.3 deg of noise-free bias.
            if (withFixes && ++tick % 25 == 0) {
                const rosa::TimePoint measured = rig.clock.now() - std::chrono::milliseconds(200);
                while (truth.size() > 1 && truth[1].first <= measured)
                    truth.pop_front();
                Pose p = truth.front().second;
                p.x_mm += 3;
                p.heading_rad += degToRad(0.3);
                rig.engine.positionFix(p, measured);
            }
        });
        if (withFixes) {
            EXPECT_EQ(rig.engine.status().position_source, "localization");
        }
        return distance(rig.drive.truePose(), t.x, t.y);
    };
    const double odometryOnly = attempt(false);
    const double closedLoop = attempt(true);
    EXPECT_GT(odometryOnly, 200.0);
    EXPECT_LT(closedLoop, 30.0);
}

TEST(Odometry, FollowsTheSimulatedTruth) {
    SimulationConfig sim;  // 1 % noise per track
    sim.truth.left_slip = 0.1;
    sim.truth.right_slip = 0.1;
    EngineConfig config;
    config.parameters.left_slip = 0.1;  // the parameters know the slip
    config.parameters.right_slip = 0.1;
    Rig rig(sim, config);
    DriveCommand d;
    d.mode = DriveMode::TurnAngle;
    d.radius_mm = -1500;
    d.omega_deg_s = 6;
    d.angle_deg = 120;
    ASSERT_TRUE(rig.engine.drive(d, 1).ok);
    ASSERT_TRUE(rig.runToEnd(1));
    const Pose truth = rig.drive.truePose();
    const Pose odo = rig.engine.status().pose;
    const double travelled = 1500 * degToRad(120);
    EXPECT_LT(std::hypot(truth.x_mm - odo.x_mm, truth.y_mm - odo.y_mm), 0.01 * travelled);
    EXPECT_LT(std::abs(radToDeg(wrapAngle(truth.heading_rad - odo.heading_rad))), 1.0);
    // And the speeds it reports are those of the simulated tracks.
    EXPECT_NEAR(rig.engine.status().speed_mm_s, 0.0, 1.0);
}

TEST(Odometry, UnitsOfTheEncoders) {
    MobilityParameters p;
    Odometry odo(p, 20.0);
    rosa::TimePoint t0{};
    odo.update({0, 0, t0});
    odo.update({20000, 20000, t0 + std::chrono::seconds(10)});  // 1000 mm in 10 s
    EXPECT_NEAR(odo.pose().y_mm, 1000, 1e-9);
    EXPECT_NEAR(odo.speed_mm_s(), 100, 1e-9);
    EXPECT_NEAR(odo.distance_mm(), 1000, 1e-9);
}

TEST(Acceleration, TheTracksRampAtTheConfiguredRate) {
    EngineConfig config;
    config.accelerations.left_acceleration_mm_s2 = 100;
    config.accelerations.right_acceleration_mm_s2 = 100;
    Rig rig(Rig::quietSimulation(), config);
    ASSERT_TRUE(rig.engine.drive(basic(200, 200), 1).ok);
    rig.run(1.0);
    // 1 s at 100 mm/s^2: 100 mm/s, not 200.
    EXPECT_NEAR(rig.drive.beltSpeeds().left_mm_s, 100, 5);
    rig.run(1.5);
    EXPECT_NEAR(rig.drive.beltSpeeds().left_mm_s, 200, 1);
}

}  // namespace
