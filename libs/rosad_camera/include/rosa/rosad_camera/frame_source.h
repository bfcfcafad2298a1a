#pragma once
// The rover camera's one hardware seam: a FrameSource turns a camera on, delivers BGR
// frames, and turns it off. Two implementations: a V4L2 camera through cv::VideoCapture
// by device id, and the simulated rover camera (rosa::scene::RoverCameraRenderer over the
// --sim world). withFaults() unplugs either on demand (tests, `sim_faults`).

#include <opencv2/core.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace rosa::rosad {
class SimulatedRover;
}

namespace rosa::rosad_camera {

// The camera cannot be opened or stopped delivering (unplugged, busy, refused).
class CameraError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class FrameSource {
  public:
    virtual ~FrameSource() = default;
    // "V4L2 device 0", "simulated rover camera".
    virtual std::string description() const = 0;
    // Turns the camera on for frames of about this size. CameraError with the reason.
    virtual void open(int width, int height) = 0;
    // What the driver refused of the last open() ("asked 640x480, got 320x240"), or empty.
    virtual std::string refused() const { return {}; }
    // The next frame (CV_8UC3, BGR). CameraError when none comes.
    virtual cv::Mat grab() = 0;
    // Turns the camera off. Idempotent.
    virtual void close() = 0;
};

using SourceFactory = std::function<std::unique_ptr<FrameSource>()>;

std::unique_ptr<FrameSource> makeV4l2Source(int deviceId);

// Renders the rover's front view at the rover's true pose (SimulatedRover::truePose();
// (-3000, 0) facing the lander while no mobility module has set it). `rover` must outlive
// the source.
std::unique_ptr<FrameSource> makeSimulatedSource(const rosad::SimulatedRover& rover);

// A switch that unplugs a camera: while `unplugged`, open() and grab() fail as a camera
// pulled out of its USB port does.
struct CameraFaults {
    std::atomic<bool> unplugged{false};
};
std::unique_ptr<FrameSource> withFaults(std::unique_ptr<FrameSource> source,
                                        std::shared_ptr<CameraFaults> faults);

}  // namespace rosa::rosad_camera
