#pragma once
// Replay of a recorded capture set as a camera: each read returns the set's frame of this
// camera for the LEDs lit now (asked of `litNow`, the replayed marker board), so the
// tracker runs its whole procedure on recorded images. Cropped sets are pasted into a
// whole frame (zero outside the recorded regions, the same in every state).

#include <functional>
#include <vector>

#include "rosa/camera/frame_source.h"
#include "rosa/capture/capture_set.h"

namespace rosa::camera {

class ReplayCamera final : public FrameSource {
  public:
    using LitLeds = std::function<std::vector<rosa::Led>()>;
    ReplayCamera(capture::CaptureSet set, capture::Camera which, LitLeds litNow,
                 Clock& clock = SteadyClock::instance());

    std::string description() const override;
    cv::Size frameSize() const override { return set_.manifest.imageSize; }
    double framesPerSecond() const override { return 15.0; }
    // CameraError when the set holds no frame of this camera for the LEDs lit now.
    Frame nextFrame(Duration timeout) override;

  private:
    capture::CaptureSet set_;
    capture::Camera which_;
    LitLeds litNow_;
    Clock& clock_;
    std::uint64_t sequence_ = 0;
};

}  // namespace rosa::camera
