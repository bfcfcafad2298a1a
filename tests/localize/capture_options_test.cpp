// Capture sets taken with several exposures per state and stored as crops: the localizer
// averages the exposures and reads crops as the very pixels of the whole frames.
#include "rosa/scene/renderer.h"
#include "rosa/stereo/localizer.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>

using namespace rosa;
using capture::Camera;
using rosa::Led;

namespace {

struct Scene {
    scene::RoverPose pose;
    frames::PtuAngles angles;
    double brightness = 0;
};

Scene sceneAt(double x, double y, double heading) {
    Scene s;
    s.pose.xMm = x;
    s.pose.yMm = y;
    s.pose.headingDeg = heading;
    const Eigen::Vector3d middle = scene::ledPositionBase(s.pose, Led::Middle);
    s.angles = scene::aimAt(rosa::testing::thesisCalibration(), middle);
    const scene::Renderer renderer(rosa::testing::thesisCalibration());
    const double range =
        (renderer.cameraToBase(Camera::Left, s.angles).translation() - middle).norm();
    s.brightness = renderer.brightnessForPeak(range, 120);
    return s;
}

size_t pixels(const capture::CaptureSet& set) {
    size_t n = 0;
    for (const auto& image : set.images) {
        n += image.total();
    }
    return n;
}

}  // namespace

TEST(CaptureOptions, CroppedSetsLocalizeLikeWholeFrames) {
    const scene::Renderer renderer(rosa::testing::thesisCalibration());
    const std::vector<Led> leds(std::begin(rosa::kAllLeds), std::end(rosa::kAllLeds));
    for (const Scene& s :
         {sceneAt(-1000, 0, 135), sceneAt(-2500, 300, 150), sceneAt(-9000, 0, 135)}) {
        SCOPED_TRACE(s.pose.xMm);
        const auto whole = renderer.renderCaptureSet(s.angles, s.pose, leds, s.brightness, 5);
        scene::CaptureOptions crop;
        crop.cropMarginPx = 16;
        const auto cropped =
            renderer.renderCaptureSet(s.angles, s.pose, leds, s.brightness, 5, crop);
        ASSERT_EQ(cropped.images.size(), whole.images.size());
        EXPECT_LT(pixels(cropped), pixels(whole) / 10);
        for (const auto& frame : cropped.manifest.frames) {
            EXPECT_TRUE(frame.roi.has_value()) << frame.file;
        }
        // Every crop holds the whole frame's pixels.
        for (size_t i = 0; i < cropped.images.size(); ++i) {
            const cv::Rect r = *cropped.manifest.frames[i].roi;
            EXPECT_EQ(cv::norm(cropped.images[i], whole.images[i](r), cv::NORM_INF), 0);
        }
        const stereo::Localizer localizer(rosa::testing::thesisCalibration());
        const auto a = localizer.localize(whole), b = localizer.localize(cropped);
        for (Led led : leds) {
            SCOPED_TRACE(rosa::ledName(led));
            ASSERT_TRUE(a.leds.at(led).ok && b.leds.at(led).ok) << b.leds.at(led).error;
            // Only the background statistics differ (sampled from the crop); that moves
            // the centroid by far less than its noise (~0.02 px).
            EXPECT_NEAR(a.leds.at(led).left.centroid.x, b.leds.at(led).left.centroid.x, 0.005);
            EXPECT_NEAR(a.leds.at(led).left.centroid.y, b.leds.at(led).left.centroid.y, 0.005);
            EXPECT_NEAR(a.leds.at(led).right.centroid.x, b.leds.at(led).right.centroid.x, 0.005);
            EXPECT_NEAR(a.leds.at(led).left.noise, b.leds.at(led).left.noise,
                        0.15 * a.leds.at(led).left.noise);
        }
    }
}

TEST(CaptureOptions, ExposuresAreAveraged) {
    const scene::Renderer renderer(rosa::testing::thesisCalibration());
    const Scene s = sceneAt(-2500, 0, 135);
    scene::CaptureOptions options;
    options.exposures = 4;
    options.cropMarginPx = 16;
    const auto set =
        renderer.renderCaptureSet(s.angles, s.pose, {Led::Middle}, s.brightness, 8, options);
    // 2 states x 2 cameras x 4 exposures, named by exposure.
    ASSERT_EQ(set.images.size(), 16u);
    EXPECT_EQ(set.manifest.frames[2].file, "left-off-2.png");
    EXPECT_EQ(set.manifest.truth->at("capture").at("exposures"), 4);
    // Successive exposures are different frames of the same scene.
    EXPECT_GT(cv::norm(set.images[0], set.images[2], cv::NORM_L1), 0);

    stereo::LocalizerSettings first;
    first.maxExposures = 1;
    const auto one = stereo::Localizer(rosa::testing::thesisCalibration(), first).localize(set);
    const auto all = stereo::Localizer(rosa::testing::thesisCalibration()).localize(set);
    ASSERT_TRUE(one.positionOk && all.positionOk);
    EXPECT_EQ(one.leds.at(Led::Middle).exposures, 1);
    EXPECT_EQ(all.leds.at(Led::Middle).exposures, 4);
    // The averaged difference image is half as noisy.
    EXPECT_NEAR(all.leds.at(Led::Middle).left.noise / one.leds.at(Led::Middle).left.noise, 0.5,
                0.12);
    EXPECT_EQ(stereo::toJson(all)["leds"]["middle"]["exposures"], 4);
}

TEST(CaptureOptions, LitRegionOutsideTheAllOffRegionIsAnError) {
    const scene::Renderer renderer(rosa::testing::thesisCalibration());
    const Scene s = sceneAt(-2000, 0, 135);
    scene::CaptureOptions crop;
    crop.cropMarginPx = 8;
    auto set = renderer.renderCaptureSet(s.angles, s.pose, {Led::Middle}, s.brightness, 3, crop);
    // Move the left lit crop off the all-off crop (an in-memory set, not read from disk).
    set.manifest.frames[2].roi->x += 200;
    const auto result = stereo::Localizer(rosa::testing::thesisCalibration()).localize(set);
    EXPECT_FALSE(result.positionOk);
    EXPECT_NE(result.leds.at(Led::Middle).error.find("not inside"), std::string::npos)
        << result.leds.at(Led::Middle).error;
}
