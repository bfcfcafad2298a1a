#pragma once
// The simulated rover camera: what the camera at the rover's front sees of the site, for
// a rover pose on the ground (the site frame of rosa/rosad/simulated_rover.h: origin at
// the foot of the lander's mast, Z up, heading counter-clockwise from +X). The same world
// as the lander cameras' Renderer: its ground texture (the long wavelengths) with fine
// gravel on top that fades with distance, the lander as a few boxes at the origin (the
// mast, the camera bar with its two cameras, the deck on four legs), a hazy horizon and
// the sky, and sensor noise. Built to be cheap (one pass over precomputed rays, the lander
// as filled polygons): docs/camera-protocol.md gives the measured cost.

#include <opencv2/core.hpp>

#include <cstdint>

namespace rosa::scene {

struct RoverCameraOptions {
    int width = 640;
    int height = 480;
    double horizontalFovDeg = 60;
    double heightMm = 150;         // above the ground
    double forwardOffsetMm = 300;  // ahead of the rover's centre (its front)
    double tiltDownDeg = 8;
    double noiseDn = 2.0;  // sigma-like amplitude of the sensor noise, grey levels
};

// Where the rover stands: the site frame (millimetres, degrees).
struct RoverCameraPose {
    double xMm = -2000;
    double yMm = 0;
    double headingDeg = 180;
};

class RoverCameraRenderer {
  public:
    // std::invalid_argument for a size outside 16..4096 or a field of view outside 10..150.
    explicit RoverCameraRenderer(RoverCameraOptions options = {});

    // One BGR frame (CV_8UC3). The same pose and seed give the same frame.
    cv::Mat render(const RoverCameraPose& pose, std::uint64_t noiseSeed) const;

    const RoverCameraOptions& options() const { return options_; }

  private:
    void drawLander(cv::Mat& image, const RoverCameraPose& pose) const;

    static constexpr int kNoiseMargin = 64;

    RoverCameraOptions options_;
    double fx_ = 0;
    // At half resolution, per pixel (CV_32FC4): where its ray meets the ground in the
    // rover's frame (forward, left, mm), the range to it, and the haze there (0..1; < 0:
    // the ray sees the sky).
    cv::Mat rays_;
    cv::Mat sky_;  // CV_8UC3, half resolution: the sky and the haze, whatever the heading
    cv::Mat noiseUp_, noiseDown_;  // CV_8UC3, full resolution plus a margin for offsets
};

}  // namespace rosa::scene
