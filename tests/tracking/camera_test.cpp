// The simulated lander cameras behave like webcams: frames at their rate, delivered late, so
// the first frame read after an LED switch can still show the old state.
#include "rosa/camera/simulated_camera.h"

#include <gtest/gtest.h>

#include <atomic>

#include "rosa/calib/calibration.h"
#include "rosa/testing/camera_world.h"
#include "rosa/testing/thesis_calibration.h"

using namespace rosa;
using namespace std::chrono_literals;

namespace {

struct SwitchableWorld {
    std::atomic<bool> lit{false};
    scene::RoverPose pose;
    frames::PtuAngles angles;
    camera::WorldState probe() const {
        return rosa::testing::middleLedWorld(pose, angles, lit.load(), 1.0);
    }
};

// Mean grey level in a 5x5 box around the LED's true image.
double ledLevel(const cv::Mat& image, const Eigen::Vector2d& px) {
    const cv::Rect box(static_cast<int>(px.x()) - 2, static_cast<int>(px.y()) - 2, 5, 5);
    return cv::mean(image(box))[0];
}

}  // namespace

TEST(SimulatedCamera, FirstFrameAfterASwitchIsStaleAndIsSkipped) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    auto renderer = std::make_shared<scene::Renderer>(calibration);
    SwitchableWorld world;
    world.pose.xMm = -3000;
    world.angles = scene::aimAt(calibration, scene::ledPositionBase(world.pose, Led::Middle));
    camera::WorldSampler sampler([&] { return world.probe(); }, SteadyClock::instance(), 5ms);
    camera::SimulatedCameraOptions options;
    options.framesPerSecond = 30;
    options.latencyFrames = 2;
    camera::SimulatedCamera cam(capture::Camera::Left, renderer, sampler, options);
    const Eigen::Vector2d px =
        renderer->truth(capture::Camera::Left, world.angles, world.pose, Led::Middle).pixel;

    const camera::Frame dark = cam.nextFrame(1s);
    world.lit = true;
    const TimePoint switched = SteadyClock::instance().now();
    // Read at once: what arrives was exposed before the switch (two frames of latency).
    const camera::Frame stale = cam.nextFrame(1s);
    EXPECT_LT(stale.exposureStart(), switched);
    EXPECT_LT(ledLevel(stale.image, px), ledLevel(dark.image, px) + 20);
    int dropped = 0;
    const camera::Frame fresh = cam.frameExposedAfter(switched, 1s, &dropped);
    EXPECT_GE(fresh.exposureStart(), switched);
    EXPECT_GE(dropped, 1);
    EXPECT_GT(ledLevel(fresh.image, px), ledLevel(dark.image, px) + 50);
    EXPECT_GT(fresh.sequence, stale.sequence);
}

TEST(SimulatedCamera, AFullBrightnessLedCloseBySaturates) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    auto renderer = std::make_shared<scene::Renderer>(calibration);
    SwitchableWorld world;
    world.lit = true;
    world.pose.xMm = -1500;
    world.angles = scene::aimAt(calibration, scene::ledPositionBase(world.pose, Led::Middle));
    camera::WorldSampler sampler([&] { return world.probe(); }, SteadyClock::instance(), 5ms);
    camera::SimulatedCamera cam(capture::Camera::Left, renderer, sampler);
    const camera::Frame f = cam.nextFrame(1s);
    double peak = 0;
    cv::minMaxLoc(f.image, nullptr, &peak);
    EXPECT_EQ(peak, 255);
}

TEST(SimulatedCamera, AnUnpluggedCameraFailsEveryRead) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    auto renderer = std::make_shared<scene::Renderer>(calibration);
    SwitchableWorld world;
    camera::WorldSampler sampler([&] { return world.probe(); }, SteadyClock::instance(), 5ms);
    camera::SimulatedCamera cam(capture::Camera::Right, renderer, sampler);
    cam.unplug();
    EXPECT_THROW(cam.nextFrame(1s), camera::CameraError);
}
