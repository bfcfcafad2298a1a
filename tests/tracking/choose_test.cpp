// A weak LED is chosen, not refused: where one camera sees two comparable blobs, both
// cameras together tell which is the LED (the epipolar constraint), and where that still
// leaves two, the predicted position does; the localizer says which rule chose. Also the
// replayed camera: a recorded capture set played back through the camera seam gives the
// same localization as the set itself.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "rosa/camera/replay_camera.h"
#include "rosa/scene/renderer.h"
#include "rosa/stereo/localizer.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

using namespace rosa;

namespace {

// A weak LED far away (13 m, a fifth of full brightness), and a spot of comparable signal
// painted into one lit frame at `spurious` (a reflection, a glint).
capture::CaptureSet weakLedWithAGlint(const scene::Renderer& renderer, capture::Camera camera,
                                      cv::Point2d spurious, scene::RoverPose& pose,
                                      frames::PtuAngles& angles) {
    pose.xMm = -13000;
    angles = scene::aimAt(renderer.calibration(), scene::ledPositionBase(pose, Led::Middle));
    capture::CaptureSet set = renderer.renderCaptureSet(angles, pose, {Led::Middle}, 0.2, 7);
    for (std::size_t i = 0; i < set.manifest.frames.size(); ++i) {
        const capture::Frame& f = set.manifest.frames[i];
        if (f.camera == camera && !f.lit.empty()) {
            cv::Mat& image = set.images[i];
            const cv::Point2d led =
                renderer.truth(camera, angles, pose, Led::Middle).pixel.x() > 0
                    ? cv::Point2d(renderer.truth(camera, angles, pose, Led::Middle).pixel.x(),
                                  renderer.truth(camera, angles, pose, Led::Middle).pixel.y())
                    : cv::Point2d(0, 0);
            // Copy the LED's own spot (so the signal is comparable) to the glint's place.
            const cv::Rect from(static_cast<int>(led.x) - 4, static_cast<int>(led.y) - 4, 9, 9);
            const cv::Rect to(static_cast<int>(spurious.x) - 4, static_cast<int>(spurious.y) - 4, 9,
                              9);
            cv::Mat spot;
            image(from).copyTo(spot);
            cv::Mat target = image(to);
            cv::max(target, spot, target);
        }
    }
    return set;
}

}  // namespace

TEST(ChooseCandidates, TheEpipolarConstraintPicksTheLedOfAnAmbiguousCamera) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    const scene::Renderer renderer(calibration);
    scene::RoverPose pose;
    frames::PtuAngles angles;
    // 60 px above the LED in the left image: no point there matches the right image's blob.
    const capture::CaptureSet set =
        weakLedWithAGlint(renderer, capture::Camera::Left, {320, 150}, pose, angles);
    const stereo::Localizer localizer(calibration);
    const stereo::Localization l = localizer.localize(set);
    const stereo::LedResult& middle = l.leds.at(Led::Middle);
    ASSERT_TRUE(middle.ok) << middle.error;
    EXPECT_EQ(middle.chosenBy, "epipolar");
    const Eigen::Vector3d truth = scene::ledPositionBase(pose, Led::Middle);
    EXPECT_LT((middle.baseMm - truth).norm(), 0.005 * 13000);
    // The same set with the glint off: one blob each, the plain rule.
    const capture::CaptureSet clean =
        renderer.renderCaptureSet(angles, pose, {Led::Middle}, 0.2, 7);
    EXPECT_EQ(localizer.localize(clean).leds.at(Led::Middle).chosenBy, "single blob");
}

TEST(ChooseCandidates, WhereBothPairsFitThePredictionChoosesOrItRefuses) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    const scene::Renderer renderer(calibration);
    scene::RoverPose pose;
    frames::PtuAngles angles;
    // A glint where a point on the right camera's ray through the LED, at 60 % of its
    // range, shows in the left image: with the right camera's one blob it satisfies the
    // epipolar constraint too, at another depth.
    scene::RoverPose probe;
    probe.xMm = -13000;
    const frames::PtuAngles a0 =
        scene::aimAt(calibration, scene::ledPositionBase(probe, Led::Middle));
    const Eigen::Vector3d led = scene::ledPositionBase(probe, Led::Middle);
    const Eigen::Vector3d rightCentre =
        renderer.cameraToBase(capture::Camera::Right, a0).translation();
    const Eigen::Vector3d ghost = rightCentre + 0.6 * (led - rightCentre);
    scene::RoverPose ghostPose = probe;
    ghostPose.xMm = ghost.x();
    ghostPose.yMm = ghost.y();
    ghostPose.ledHeightMm = ghost.z();
    const Eigen::Vector2d px =
        renderer.truth(capture::Camera::Left, a0, ghostPose, Led::Middle).pixel;
    const capture::CaptureSet set =
        weakLedWithAGlint(renderer, capture::Camera::Left, {px.x(), px.y()}, pose, angles);
    const stereo::Localizer localizer(calibration);
    const stereo::Localization blind = localizer.localize(set);
    EXPECT_FALSE(blind.leds.at(Led::Middle).ok);
    EXPECT_NE(blind.leds.at(Led::Middle).error.find("no predicted position"), std::string::npos)
        << blind.leds.at(Led::Middle).error;
    const Eigen::Vector3d truth = scene::ledPositionBase(pose, Led::Middle);
    const stereo::Predictions predicted{{Led::Middle, truth + Eigen::Vector3d(150, 80, 0)}};
    const stereo::Localization l = localizer.localize(set, &predicted);
    const stereo::LedResult& middle = l.leds.at(Led::Middle);
    ASSERT_TRUE(middle.ok) << middle.error;
    EXPECT_EQ(middle.chosenBy, "prediction");
    EXPECT_LT((middle.baseMm - truth).norm(), 0.005 * 13000);
}

TEST(ReplayCamera, ARecordedSetPlayedBackLocalizesAsTheSetItself) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    const capture::CaptureSet set =
        capture::readCaptureSet(rosa::testing::sourceDir() / "data/recordings/line-02.0m");
    std::vector<Led> lit;
    camera::ReplayCamera left(set, capture::Camera::Left, [&] { return lit; });
    camera::ReplayCamera right(set, capture::Camera::Right, [&] { return lit; });
    // The tracker's sequence: all off, then each LED alone.
    capture::CaptureSet replayed;
    replayed.manifest.imageSize = set.manifest.imageSize;
    replayed.manifest.panDeg = set.manifest.panDeg;
    replayed.manifest.tiltDeg = set.manifest.tiltDeg;
    const auto take = [&](std::vector<Led> on) {
        lit = on;
        for (auto* cam : {&left, &right}) {
            capture::Frame f;
            f.camera = cam == &left ? capture::Camera::Left : capture::Camera::Right;
            f.lit = on;
            f.file = "x.png";
            replayed.manifest.frames.push_back(f);
            replayed.images.push_back(cam->nextFrame(std::chrono::seconds(1)).image);
        }
    };
    take({});
    for (Led led : set.manifest.ledsCaptured())
        take({led});
    const stereo::Localizer localizer(calibration);
    const stereo::Localization a = localizer.localize(set), b = localizer.localize(replayed);
    ASSERT_TRUE(a.positionOk && b.positionOk);
    EXPECT_LT((a.roverBaseMm - b.roverBaseMm).norm(), 0.5);
    lit = {Led::Middle, Led::Front};  // never recorded together
    EXPECT_THROW(left.nextFrame(std::chrono::seconds(1)), camera::CameraError);
}
