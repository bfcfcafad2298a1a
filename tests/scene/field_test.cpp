// The field world (scene/field.h): each effect is present, of its size, where it should be,
// and nothing of it leaks into a world without it. Noise-free renders isolate the geometry.
#include "rosa/scene/field.h"
#include "rosa/scene/renderer.h"
#include "rosa/testing/scene.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace rosa;
using capture::Camera;
using rosa::Led;
using rosa::testing::noiseFree;

namespace {

scene::FieldEffects only(void (*on)(scene::FieldEffects&), std::uint64_t seed = 7) {
    scene::FieldEffects e = scene::FieldEffects::none(seed);
    on(e);
    return e;
}

// Flux-weighted centroid of (on - off) in a window around `centre`.
Eigen::Vector2d centroid(const cv::Mat& off, const cv::Mat& on, const Eigen::Vector2d& centre,
                         int half) {
    double flux = 0, sx = 0, sy = 0;
    for (int v = static_cast<int>(centre.y()) - half; v <= static_cast<int>(centre.y()) + half;
         ++v) {
        for (int u = static_cast<int>(centre.x()) - half; u <= static_cast<int>(centre.x()) + half;
             ++u) {
            const double w = on.at<uint8_t>(v, u) - off.at<uint8_t>(v, u);
            flux += w;
            sx += w * u;
            sy += w * v;
        }
    }
    return {sx / flux, sy / flux};
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

}  // namespace

TEST(FieldWorld, TheSameSeedDrawsTheSameWorldAndAnotherSeedAnother) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    const scene::FieldEffects effects;  // every effect on, seed 1
    const scene::FieldWorld a = scene::drawFieldWorld(nominal, effects);
    const scene::FieldWorld b = scene::drawFieldWorld(nominal, effects);
    EXPECT_EQ(scene::toJson(a).dump(), scene::toJson(b).dump());
    EXPECT_EQ(a.cameras.left.ox, b.cameras.left.ox);
    scene::FieldEffects other = effects;
    other.seed = 2;
    const scene::FieldWorld c = scene::drawFieldWorld(nominal, other);
    EXPECT_NE(a.cameras.left.ox, c.cameras.left.ox);
    EXPECT_NE(a.asBuilt.tiltAxisOffsetMm, c.asBuilt.tiltAxisOffsetMm);
    EXPECT_NE(a.panZeroDeg, c.panZeroDeg);

    // Same seed, same rendered frames; each effect its own stream: switching the LEDs off
    // leaves the cameras' draw alone.
    scene::RoverPose pose;
    pose.xMm = -3000;
    const auto angles = scene::aimAt(nominal, scene::ledPositionBase(pose, Led::Middle));
    const scene::Renderer ra(a.cameras, {}, a.asBuilt), rb(b.cameras, {}, b.asBuilt);
    const scene::LedStates lit{{Led::Middle, {true, 0.05}}};
    EXPECT_TRUE(sameBytes(ra.render(Camera::Left, angles, pose, lit, 5),
                          rb.render(Camera::Left, angles, pose, lit, 5)));
    scene::FieldEffects noLeds = effects;
    noLeds.ledPlacement = false;
    const scene::FieldWorld d = scene::drawFieldWorld(nominal, noLeds);
    EXPECT_EQ(d.cameras.left.ox, a.cameras.left.ox);
    EXPECT_EQ(d.cameras.lander.T1, a.cameras.lander.T1);
    EXPECT_TRUE(d.asBuilt.ledOffsetMm[1].isZero());
    EXPECT_FALSE(a.asBuilt.ledOffsetMm[1].isZero());
}

TEST(FieldWorld, EveryEffectOffRendersTheNominalBytes) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    const scene::FieldWorld w = scene::drawFieldWorld(nominal, scene::FieldEffects::none(3));
    EXPECT_TRUE(w.asBuilt.tiltAxisOffsetMm.isZero());
    EXPECT_EQ(w.panZeroDeg, 0);
    EXPECT_FALSE(w.left.any());
    const scene::Renderer plain(nominal), field(w.cameras, {}, w.asBuilt);
    scene::RoverPose pose;
    pose.xMm = -4000;
    pose.headingDeg = 135;
    const auto angles = scene::aimAt(nominal, scene::ledPositionBase(pose, Led::Middle));
    const scene::LedStates lit{{Led::Front, {true, 0.1}}};
    for (Camera camera : {Camera::Left, Camera::Right}) {
        EXPECT_TRUE(sameBytes(plain.render(camera, angles, pose, lit, 9),
                              field.render(camera, angles, pose, lit, 9)));
    }
}

TEST(FieldWorld, IntrinsicsOffByTable3MoveTheSpotByTheExpectedPixels) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    const scene::FieldWorld w = scene::drawFieldWorld(
        nominal, only([](scene::FieldEffects& e) { e.cameraIntrinsics = true; }));
    // The drawn offsets are of Table 3's size (one draw: within 4 sigma), and not zero.
    const double dox = w.cameras.left.ox - nominal.left.ox;
    const double dfx = w.cameras.left.fx - nominal.left.fx;
    EXPECT_GT(std::fabs(dox), 1e-6);
    EXPECT_LT(std::fabs(dox), 4 * 4.12);
    EXPECT_LT(std::fabs(dfx), 4 * 2.59);
    EXPECT_EQ(w.cameras.lander.T1, nominal.lander.T1);  // the pose is another effect

    const scene::Realism realism = noiseFree();
    const scene::Renderer plain(nominal, realism), field(w.cameras, realism, w.asBuilt);
    scene::RoverPose pose;
    pose.xMm = -2500;
    pose.yMm = -400;
    const auto angles =
        scene::aimAt(nominal, scene::ledPositionBase(pose, Led::Middle), {200, 150});
    const scene::LedStates lit{{Led::Middle, {true, 0.02}}};
    for (Camera camera : {Camera::Left, Camera::Right}) {
        const calib::CameraModel& m = camera == Camera::Left ? nominal.left : nominal.right;
        const calib::CameraModel& f = camera == Camera::Left ? w.cameras.left : w.cameras.right;
        const auto t0 = plain.truth(camera, angles, pose, Led::Middle);
        const auto t1 = field.truth(camera, angles, pose, Led::Middle);
        ASSERT_TRUE(t0.visible && t1.visible);
        // pixel = f * distorted normalized + o, skew 0: the shift is df * xd + do.
        const double xd = (t0.pixel.x() - m.ox) / m.fx, yd = (t0.pixel.y() - m.oy) / m.fy;
        const Eigen::Vector2d expected((f.fx - m.fx) * xd + (f.ox - m.ox),
                                       (f.fy - m.fy) * yd + (f.oy - m.oy));
        EXPECT_NEAR((t1.pixel - t0.pixel - expected).norm(), 0, 1e-6);
        EXPECT_GT(expected.norm(), 0.3);  // a shift the detector sees
        // ... and the rendered spot moves by it.
        const cv::Mat off0 = plain.render(camera, angles, pose, {}, 1);
        const cv::Mat on0 = plain.render(camera, angles, pose, lit, 1);
        const cv::Mat off1 = field.render(camera, angles, pose, {}, 1);
        const cv::Mat on1 = field.render(camera, angles, pose, lit, 1);
        const Eigen::Vector2d c0 = centroid(off0, on0, t0.pixel, 8);
        const Eigen::Vector2d c1 = centroid(off1, on1, t1.pixel, 8);
        EXPECT_NEAR((c1 - c0 - expected).norm(), 0, 0.05);
    }
}

TEST(FieldWorld, CameraPoseOffMovesTheCameraAboutItsOwnCentre) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    const scene::FieldWorld w =
        scene::drawFieldWorld(nominal, only([](scene::FieldEffects& e) { e.cameraPose = true; }));
    const scene::Renderer plain(nominal), field(w.cameras, {}, w.asBuilt);
    const frames::PtuAngles angles{5, -20};
    const Eigen::Isometry3d a = plain.cameraToBase(Camera::Left, angles);
    const Eigen::Isometry3d b = field.cameraToBase(Camera::Left, angles);
    const double turned =
        Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
    EXPECT_GT(turned, 0.01);
    EXPECT_LT(turned, 4 * 0.4);  // 4 sigma of the three axes together
    EXPECT_LT((a.translation() - b.translation()).norm(), 4 * 3.9 * std::sqrt(3.0));
    EXPECT_NE(w.cameras.stereo.T, nominal.stereo.T);
    EXPECT_EQ(w.cameras.left.fx, nominal.left.fx);  // intrinsics are another effect
}

TEST(FieldWorld, PtuAxisOffsetPutsAPointWhereTheNominalChainDoesNot) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    scene::FieldEffects e = scene::FieldEffects::none(11);
    e.ptuAxisOffset = true;
    e.axisOffsetSigmaMm = 5;
    const scene::FieldWorld w = scene::drawFieldWorld(nominal, e);
    const Eigen::Vector3d d = w.asBuilt.tiltAxisOffsetMm;
    ASSERT_GT(std::hypot(d.x(), d.z()), 0.5);
    EXPECT_EQ(d.y(), 0);  // along the tilt axis an offset changes nothing
    const scene::Renderer plain(nominal), field(w.cameras, {}, w.asBuilt);
    // At tilt 0 the axes' offset does not show; tilted, the camera moves by
    // Rz(pan) (d - Ry(tilt) d).
    const frames::PtuAngles level{12, 0}, tilted{12, -30};
    EXPECT_NEAR((plain.cameraToBase(Camera::Left, level).matrix() -
                 field.cameraToBase(Camera::Left, level).matrix())
                    .norm(),
                0, 1e-9);
    const Eigen::Vector3d moved = field.cameraToBase(Camera::Left, tilted).translation() -
                                  plain.cameraToBase(Camera::Left, tilted).translation();
    const Eigen::Vector3d expected =
        frames::ptuRotation(12, 0) * (d - frames::ptuRotation(0, -30) * d);
    EXPECT_NEAR((moved - expected).norm(), 0, 1e-9);
    EXPECT_GT(moved.norm(), 0.1);
    // A point at 1.5 m lands on another pixel.
    scene::RoverPose pose;
    pose.xMm = -1500;
    const auto a = scene::aimAt(nominal, scene::ledPositionBase(pose, Led::Middle));
    const double shift = (field.truth(Camera::Left, a, pose, Led::Middle).pixel -
                          plain.truth(Camera::Left, a, pose, Led::Middle).pixel)
                             .norm();
    EXPECT_GT(shift, 0.05);
}

TEST(FieldWorld, LedsSitWithinTheirPlacementOfTheBoardLayout) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    const scene::FieldWorld w =
        scene::drawFieldWorld(nominal, only([](scene::FieldEffects& e) { e.ledPlacement = true; }));
    const scene::Renderer field(w.cameras, {}, w.asBuilt);
    scene::RoverPose pose;
    pose.xMm = -3000;
    pose.headingDeg = 90;  // forward is +Y: the rover-frame offset turns with the rover
    for (Led led : rosa::kAllLeds) {
        const Eigen::Vector3d o = w.asBuilt.ledOffsetMm[static_cast<std::size_t>(led)];
        EXPECT_LE(o.cwiseAbs().maxCoeff(), 2.0);
        EXPECT_GT(o.norm(), 0);
        const Eigen::Vector3d moved = field.ledBase(pose, led) - scene::ledPositionBase(pose, led);
        EXPECT_NEAR((moved - Eigen::Vector3d(-o.y(), o.x(), o.z())).norm(), 0, 1e-9);
    }
}

TEST(FieldWorld, EachCameraHasItsOwnGainAndTheFieldReadNoise) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    scene::FieldEffects e = scene::FieldEffects::none(5);
    e.sensor = true;
    e.readNoiseDn = 0;  // gain alone first
    const scene::FieldWorld w = scene::drawFieldWorld(nominal, e);
    EXPECT_NE(w.asBuilt.gain[0], w.asBuilt.gain[1]);
    const scene::Realism realism = noiseFree();
    const scene::Renderer plain(nominal, realism), field(w.cameras, realism, w.asBuilt);
    const frames::PtuAngles angles{0, -20};
    scene::RoverPose away;
    away.xMm = 1e6;
    for (Camera camera : {Camera::Left, Camera::Right}) {
        const double g = w.asBuilt.gain[camera == Camera::Left ? 0 : 1];
        const double m0 = cv::mean(plain.render(camera, angles, away, {}, 1))[0];
        const double m1 = cv::mean(field.render(camera, angles, away, {}, 1))[0];
        EXPECT_NEAR(m1 / m0, g, 0.01);
    }
    // The field's read noise: frame-to-frame differences of a flat scene grow with it.
    scene::AsBuilt noisy = w.asBuilt;
    noisy.readNoiseDn = 2.0;
    noisy.gain = {1.0, 1.0};
    const scene::Renderer n(w.cameras, realism, noisy);
    cv::Mat d;
    cv::subtract(n.render(Camera::Left, angles, away, {}, 1),
                 n.render(Camera::Left, angles, away, {}, 2), d, cv::noArray(), CV_32F);
    cv::Scalar mean, sd;
    cv::meanStdDev(d, mean, sd);
    EXPECT_NEAR(sd[0], std::sqrt(2 * 4.0 + 2.0 / 12), 0.2);
}

TEST(FieldWorld, SizesOutOfRangeAreRefusedNamingTheSize) {
    const calib::Calibration nominal = rosa::testing::thesisCalibration();
    auto message = [&](void (*set)(scene::FieldEffects&)) {
        scene::FieldEffects e;
        set(e);
        try {
            scene::drawFieldWorld(nominal, e);
        } catch (const std::invalid_argument& x) {
            return std::string(x.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(message([](scene::FieldEffects& e) { e.jpegQuality = 0; }).find("JPEG"),
              std::string::npos);
    EXPECT_NE(message([](scene::FieldEffects& e) { e.oxSigmaPx = -1; }).find("intrinsic"),
              std::string::npos);
    EXPECT_NE(message([](scene::FieldEffects& e) { e.dropProbability = 0.9; }).find("drop"),
              std::string::npos);
    EXPECT_NE(message([](scene::FieldEffects& e) { e.axisOffsetSigmaMm = NAN; }).find("axis"),
              std::string::npos);
    EXPECT_NE(message([](scene::FieldEffects& e) { e.ledPlacementMm = 1e9; }).find("LED"),
              std::string::npos);
    EXPECT_THROW(scene::Renderer(nominal, {},
                                 [] {
                                     scene::AsBuilt a;
                                     a.gain = {0.0, 1.0};
                                     return a;
                                 }()),
                 std::invalid_argument);
}

TEST(FieldWorld, TheReportListsTheEffectsThatAreOn) {
    scene::FieldEffects e = scene::FieldEffects::none(4);
    e.compression = true;
    e.ptuAxisOffset = true;
    const nlohmann::json j = scene::toJson(e);
    EXPECT_EQ(j["seed"], 4);
    EXPECT_EQ(j["effects"], nlohmann::json({"ptu_axis_offset", "jpeg_compression"}));
    EXPECT_EQ(j["sizes"]["jpeg_compression"]["quality"], 75);
    EXPECT_EQ(scene::FieldEffects().enabled().size(), 11u);
    EXPECT_EQ(scene::FieldEffects().enabled(), scene::FieldEffects::names());
    scene::FieldEffects some;
    some.set("timestamp_jitter", false);
    EXPECT_FALSE(some.timestampJitter);
    EXPECT_EQ(some.enabled().size(), 10u);
    try {
        some.set("lens_flare", false);
        ADD_FAILURE() << "an unknown effect was accepted";
    } catch (const std::invalid_argument& x) {
        EXPECT_NE(std::string(x.what()).find("'lens_flare'"), std::string::npos);
        EXPECT_NE(std::string(x.what()).find("dropped_frames"), std::string::npos);
    }
    const nlohmann::json w =
        scene::toJson(scene::drawFieldWorld(rosa::testing::thesisCalibration(), e));
    EXPECT_TRUE(w.contains("drawn"));
    EXPECT_EQ(w["drawn"]["ptu_tilt_axis_offset_mm"][1], 0.0);
}
