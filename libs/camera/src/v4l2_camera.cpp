#include "rosa/camera/v4l2_camera.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <sstream>

namespace rosa::camera {

namespace {

// Sets a property and reads it back; a driver that ignores it is told apart from one that
// took it.
void request(cv::VideoCapture& capture, int property, double value, const char* name,
             std::vector<std::string>& refused) {
    const bool accepted = capture.set(property, value);
    const double now = capture.get(property);
    if (!accepted || std::abs(now - value) > 1e-6 * std::max(1.0, std::abs(value))) {
        std::ostringstream why;
        why << name << ": asked " << value << ", the driver reads " << now;
        refused.push_back(why.str());
    }
}

}  // namespace

V4l2Camera::V4l2Camera(int deviceId, V4l2Settings settings, Clock& clock)
    : deviceId_(deviceId), clock_(clock), capture_(std::make_unique<cv::VideoCapture>()) {
    if (deviceId < 0 || deviceId > 63)
        throw CameraError("camera id " + std::to_string(deviceId) + " is not 0..63");
    if (!capture_->open(deviceId, cv::CAP_V4L2))
        throw CameraError("cannot open /dev/video" + std::to_string(deviceId) +
                          " (no such camera, or it is busy)");
    request(*capture_, cv::CAP_PROP_FRAME_WIDTH, settings.width, "width", refused_);
    request(*capture_, cv::CAP_PROP_FRAME_HEIGHT, settings.height, "height", refused_);
    request(*capture_, cv::CAP_PROP_FPS, settings.framesPerSecond, "frame rate", refused_);
    if (settings.exposure) {
        // V4L2: 1 = manual exposure (the "auto exposure" menu's first entry).
        request(*capture_, cv::CAP_PROP_AUTO_EXPOSURE, 1, "manual exposure", refused_);
        request(*capture_, cv::CAP_PROP_EXPOSURE, *settings.exposure, "exposure", refused_);
    }
    if (settings.gain)
        request(*capture_, cv::CAP_PROP_GAIN, *settings.gain, "gain", refused_);
    size_ = {static_cast<int>(capture_->get(cv::CAP_PROP_FRAME_WIDTH)),
             static_cast<int>(capture_->get(cv::CAP_PROP_FRAME_HEIGHT))};
    fps_ = capture_->get(cv::CAP_PROP_FPS);
}

V4l2Camera::~V4l2Camera() = default;

std::string V4l2Camera::description() const {
    return "/dev/video" + std::to_string(deviceId_);
}

Frame V4l2Camera::nextFrame(Duration timeout) {
    (void)timeout;  // V4L2 read() blocks for one frame period; a dead camera fails it
    cv::Mat image;
    if (!capture_->read(image) || image.empty())
        throw CameraError(description() + ": no frame (the camera stopped or was unplugged)");
    Frame frame;
    frame.exposureEnd = clock_.now();
    frame.exposure = fromSeconds(1.0 / (fps_ > 0 ? fps_ : 15.0));
    frame.sequence = ++sequence_;
    if (image.channels() == 1) {
        frame.image = image;
    } else {
        cv::cvtColor(image, frame.image, cv::COLOR_BGR2GRAY);
    }
    return frame;
}

}  // namespace rosa::camera
