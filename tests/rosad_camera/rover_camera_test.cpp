// The simulated rover camera: the view follows the rover, shows the lander where it
// stands, the sky above the horizon, and stays cheap enough for 15 frames a second.
#include <gtest/gtest.h>

#include "rosa/scene/rover_camera.h"

namespace rosa::scene {
namespace {

// Pixels of the lander's gold deck: far more red than blue, unlike the regolith and sky.
int goldPixels(const cv::Mat& image) {
    int count = 0;
    for (int v = 0; v < image.rows; ++v)
        for (int u = 0; u < image.cols; ++u) {
            const cv::Vec3b p = image.at<cv::Vec3b>(v, u);
            count += p[2] > 3 * p[0] + 20 && p[1] > 2 * p[0] ? 1 : 0;
        }
    return count;
}

TEST(RoverCamera, TheLanderIsInViewOnlyWhenTheRoverFacesIt) {
    RoverCameraRenderer renderer;
    // 3 m in front of the lander (it stands at the origin; the rover is on -X).
    const cv::Mat facing = renderer.render({-3000, 0, 0}, 1);
    const cv::Mat away = renderer.render({-3000, 0, 180}, 1);
    ASSERT_EQ(facing.type(), CV_8UC3);
    ASSERT_EQ(facing.size(), cv::Size(640, 480));
    EXPECT_GT(goldPixels(facing), 1000);
    EXPECT_EQ(goldPixels(away), 0);
    // Nearer, the lander fills more of the view.
    EXPECT_GT(goldPixels(renderer.render({-1500, 0, 0}, 1)), 2 * goldPixels(facing));
}

TEST(RoverCamera, SkyAboveTheHorizonGroundBelow) {
    RoverCameraRenderer renderer;
    const cv::Mat image = renderer.render({-5000, 2000, 135}, 3);
    const cv::Scalar top = cv::mean(image.rowRange(0, 20));
    const cv::Scalar bottom = cv::mean(image.rowRange(460, 480));
    // The sky is bluer than the reddish ground under the rover.
    EXPECT_GT(top[0], bottom[0] + 20);
    EXPECT_LT(top[2] - top[0], bottom[2] - bottom[0]);
}

TEST(RoverCamera, TheViewMovesAsTheRoverDrivesAndNoiseFollowsTheSeed) {
    RoverCameraRenderer renderer;
    const cv::Mat a = renderer.render({-3000, 0, 200}, 1);
    const cv::Mat again = renderer.render({-3000, 0, 200}, 1);
    const cv::Mat otherNoise = renderer.render({-3000, 0, 200}, 2);
    const cv::Mat moved = renderer.render({-2900, 0, 200}, 1);
    const cv::Mat turned = renderer.render({-3000, 0, 210}, 1);
    EXPECT_EQ(cv::norm(a, again, cv::NORM_L1), 0);
    const cv::Rect ground(0, 300, 640, 180);
    const double noise = cv::norm(a(ground), otherNoise(ground), cv::NORM_L1) / ground.area();
    EXPECT_GT(noise, 0.3);  // the sensor noise differs ...
    EXPECT_LT(noise, 8);    // ... but is small
    // 100 mm of driving and 10 degrees of turning change the near ground far more.
    EXPECT_GT(cv::norm(a(ground), moved(ground), cv::NORM_L1) / ground.area(), 3 * noise);
    EXPECT_GT(cv::norm(a(ground), turned(ground), cv::NORM_L1) / ground.area(), 3 * noise);
}

TEST(RoverCamera, RefusesNonsenseSizes) {
    RoverCameraOptions options;
    options.width = 8;
    EXPECT_THROW(RoverCameraRenderer{options}, std::invalid_argument);
    options.width = 640;
    options.horizontalFovDeg = 200;
    EXPECT_THROW(RoverCameraRenderer{options}, std::invalid_argument);
}

}  // namespace
}  // namespace rosa::scene
