#pragma once
// A real webcam (the thesis's Philips SPC900NC) by its Linux device id, /dev/video<id>,
// through OpenCV's V4L2 back end. Exposure and gain are fixed on request, because an
// automatic exposure that changes between the all-off and the lit frame breaks background
// subtraction; what the driver refused is reported, not hidden.

#include <memory>
#include <optional>
#include <vector>

#include "rosa/camera/frame_source.h"

namespace cv {
class VideoCapture;
}

namespace rosa::camera {

struct V4l2Settings {
    int width = 640;
    int height = 480;
    double framesPerSecond = 15;
    std::optional<double> exposure;  // driver units; empty: leave as it is
    std::optional<double> gain;
};

class V4l2Camera final : public FrameSource {
  public:
    // Opens /dev/video<deviceId>; CameraError naming the device when it cannot.
    V4l2Camera(int deviceId, V4l2Settings settings = {}, Clock& clock = SteadyClock::instance());
    ~V4l2Camera() override;

    std::string description() const override;
    cv::Size frameSize() const override { return size_; }
    double framesPerSecond() const override { return fps_; }
    Frame nextFrame(Duration timeout) override;

    // What the driver did not take, in words ("exposure: asked 120, reads 0").
    const std::vector<std::string>& refusedSettings() const { return refused_; }

  private:
    int deviceId_;
    Clock& clock_;
    std::unique_ptr<cv::VideoCapture> capture_;
    cv::Size size_;
    double fps_ = 0;
    std::uint64_t sequence_ = 0;
    std::vector<std::string> refused_;
};

}  // namespace rosa::camera
