#pragma once
// The seam between the tracker and the lander's two cameras (docs/camera-seam.md). A frame
// source behaves like a webcam driver: frames come at the camera's rate whether or not
// anyone reads them, a few are buffered, and a read returns the oldest buffered frame, so a
// reader that paused gets stale frames first. Every frame carries the time its exposure
// ended: that, not the time it was read, says what the frame can show.

#include <opencv2/core.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "rosa/core/clock.h"

namespace rosa::camera {

// The camera failed or vanished (unplugged): reading again will not help until reopened.
class CameraError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct Frame {
    cv::Mat image;  // 8-bit grey (converted from the camera's colour as the thesis does)
    TimePoint exposureEnd{};
    Duration exposure{};         // how long the sensor integrated before exposureEnd
    std::uint64_t sequence = 0;  // the camera's frame counter (gaps: frames dropped)
    TimePoint exposureStart() const { return exposureEnd - exposure; }
};

class FrameSource {
  public:
    virtual ~FrameSource() = default;
    virtual std::string description() const = 0;
    virtual cv::Size frameSize() const = 0;
    virtual double framesPerSecond() const = 0;
    // The next buffered frame; blocks up to `timeout` for one to arrive. Throws CameraError
    // when the camera failed, and CameraError naming the time-out when none came.
    virtual Frame nextFrame(Duration timeout) = 0;
    // Reads (and drops) frames until one whose exposure began at or after `t`: the first
    // frame that can only show the scene as it was from `t` on (an LED switched at `t`).
    // When `frames` whole exposures beginning at or after `t` will have ended: the moment
    // the scene may change again without spoiling them (their delivery comes later). The
    // default assumes nothing of the camera's phase: one frame period of slack.
    virtual TimePoint exposuresEndAfter(TimePoint t, int frames) const {
        return t + fromSeconds((frames + 1) / framesPerSecond());
    }
    // Virtual so that a source can skip stale frames without decoding them.
    virtual Frame frameExposedAfter(TimePoint t, Duration timeout, int* dropped = nullptr);
};

}  // namespace rosa::camera
