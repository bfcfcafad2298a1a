#include "rosa/frames/frames.h"
#include "rosa/calib/calibration.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>

using namespace rosa;
using frames::PtuAngles;

namespace {

Eigen::Vector2d seenLeft(const calib::Calibration& c, const frames::LanderFrames& f,
                         const PtuAngles& a, const Eigen::Vector3d& base) {
    return c.left.project(f.baseToLeftCamera(a) * base);
}

// The optical axis of the left camera, in the base frame.
Eigen::Vector3d viewDirection(const frames::LanderFrames& f, const PtuAngles& a) {
    return f.leftCameraToBase(a).linear() * Eigen::Vector3d::UnitZ();
}

}  // namespace

TEST(Frames, LeftCameraCentreSitsOnTheBarAboveThePtu) {
    // Erratum 2: with P_w = P_p + T2 and R1, T1 of Table 4 the camera centre is about
    // (14, -152, +71) mm from the rotation centre: half the 400 mm bar to the side, a
    // little in front and above. Tolerance: R1's nearest rotation moves it by ~2 mm.
    const frames::LanderFrames f(rosa::testing::thesisCalibration().lander);
    const Eigen::Vector3d c = f.leftCameraCentreInPtu();
    EXPECT_NEAR(c.x(), 14, 3);
    EXPECT_NEAR(c.y(), -152, 3);
    EXPECT_NEAR(c.z(), 71, 3);
    // In the base frame the camera is ~1.58 m above the ground at every PTU angle near 0.
    EXPECT_NEAR(f.leftCameraToBase({0, 0}).translation().z(), 1511 + c.z(), 1e-9);
}

TEST(Frames, GroundBelowTheMast) {
    const frames::LanderFrames f(rosa::testing::thesisCalibration().lander);
    // The rotation centre is 1511 mm above the ground, 12.65 mm off the base origin.
    const Eigen::Vector3d centre = f.rotationCentreInBase();
    EXPECT_NEAR(centre.x(), 0, 1e-12);
    EXPECT_NEAR(centre.y(), -12.65, 1e-12);
    EXPECT_NEAR(centre.z(), 1511, 1e-12);
    // The ground point straight below it is (0, 0, -1511) in the PTU frame.
    const Eigen::Vector3d belowPtu = f.ptuToBase().inverse() * Eigen::Vector3d(0, -12.65, 0);
    EXPECT_LT((belowPtu - Eigen::Vector3d(0, 0, -1511)).norm(), 1e-12);
    // Looking down steeply (tilt -45, the lowest) the camera sees the ground ~1 m ahead:
    // that point is at the image centre row within the image, and at negative X.
    const calib::Calibration c = rosa::testing::thesisCalibration();
    const Eigen::Vector3d d = viewDirection(f, {0, -45});
    ASSERT_LT(d.z(), 0);
    const Eigen::Vector3d o = f.leftCameraToBase({0, -45}).translation();
    const Eigen::Vector3d ground = o - o.z() / d.z() * d;
    EXPECT_NEAR(ground.z(), 0, 1e-9);
    EXPECT_LT(ground.x(), -700);
    EXPECT_GT(ground.x(), -1200);
    EXPECT_LT((seenLeft(c, f, {0, -45}, ground) - Eigen::Vector2d(c.left.ox, c.left.oy)).norm(),
              0.5);
}

TEST(Frames, AtPanZeroTheCamerasLookAlongMinusX) {
    const frames::LanderFrames f(rosa::testing::thesisCalibration().lander);
    const Eigen::Vector3d d = viewDirection(f, {0, 0});
    EXPECT_LT(d.x(), -0.95);
    EXPECT_NEAR(d.y(), 0, 0.05);
    // Table 4's geometry: at tilt 0 the left camera already looks ~14 degrees down.
    EXPECT_NEAR(frames::radToDeg(std::asin(d.z())), -13.8, 0.5);
}

TEST(Frames, SignConventions) {
    const calib::Calibration c = rosa::testing::thesisCalibration();
    const frames::LanderFrames f(c.lander);
    // Positive tilt raises the view.
    EXPECT_GT(viewDirection(f, {0, 5}).z(), viewDirection(f, {0, 0}).z());
    // Positive pan turns the head counter-clockwise: an object seen at the centre moves right.
    const Eigen::Vector3d target = f.leftCameraToBase({0, -20}) * Eigen::Vector3d(0, 0, 3000);
    EXPECT_GT(seenLeft(c, f, {2, -20}, target).x(), seenLeft(c, f, {0, -20}, target).x() + 10);
    // pan_sign -1 reverses it.
    calib::LanderChain reversed = c.lander;
    reversed.panSign = -1;
    const frames::LanderFrames g(reversed);
    EXPECT_LT(seenLeft(c, g, {2, -20}, target).x(), seenLeft(c, g, {0, -20}, target).x() - 10);
}

TEST(Frames, APointSeenFromTwoOrientationsLandsInOnePlace) {
    const calib::Calibration c = rosa::testing::thesisCalibration();
    const frames::LanderFrames f(c.lander);
    const Eigen::Vector3d point(-1800, -200, 250);
    for (const PtuAngles& a : {PtuAngles{0, -30}, PtuAngles{10, -30}, PtuAngles{-35, 12}}) {
        const Eigen::Vector3d inCamera = f.baseToLeftCamera(a) * point;
        EXPECT_LT((f.leftCameraToBase(a) * inCamera - point).norm(), 1e-9);
    }
    // Both Appendix A orientations see it, at different pixels.
    const Eigen::Vector2d p0 = seenLeft(c, f, {0, -30}, point);
    const Eigen::Vector2d p10 = seenLeft(c, f, {10, -30}, point);
    for (const auto& p : {p0, p10}) {
        EXPECT_GT(p.x(), 0);
        EXPECT_LT(p.x(), 640);
        EXPECT_GT(p.y(), 0);
        EXPECT_LT(p.y(), 480);
    }
    EXPECT_GT((p0 - p10).norm(), 50);
}

TEST(Frames, PtuRotationIsEq419) {
    const Eigen::Matrix3d r = frames::ptuRotation(30, -20);
    const double p = frames::degToRad(30), t = frames::degToRad(-20);
    Eigen::Matrix3d rz, ry;
    rz << std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p), 0, 0, 0, 1;
    ry << std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t);
    EXPECT_LT((r - rz * ry).norm(), 1e-12);
}

TEST(Frames, HeadingAndInclination) {
    using frames::attitudeFromLeds;
    const Eigen::Vector3d o(-2000, 0, 250);
    EXPECT_NEAR(attitudeFromLeds(o, o + Eigen::Vector3d(250, 0, 0)).headingDeg, 0, 1e-12);
    EXPECT_NEAR(attitudeFromLeds(o, o + Eigen::Vector3d(0, 250, 0)).headingDeg, 90, 1e-12);
    EXPECT_NEAR(attitudeFromLeds(o, o + Eigen::Vector3d(-250, 0, 0)).headingDeg, 180, 1e-12);
    EXPECT_NEAR(attitudeFromLeds(o, o + Eigen::Vector3d(-1, -1, 0)).headingDeg, -135, 1e-12);
    const auto a = attitudeFromLeds(o, o + Eigen::Vector3d(-250, 0, 250 * std::tan(0.1)));
    EXPECT_NEAR(a.inclinationDeg, frames::radToDeg(0.1), 1e-9);
    EXPECT_LT(attitudeFromLeds(o, o + Eigen::Vector3d(100, 0, -5)).inclinationDeg, 0);
}

TEST(Frames, FieldOfViewEq57) {
    const auto fov = frames::fieldOfView(rosa::testing::thesisCalibration().left);
    EXPECT_NEAR(fov.horizontalDeg, 44.8, 0.05);
    EXPECT_NEAR(fov.verticalDeg, 34.4, 0.05);
}
