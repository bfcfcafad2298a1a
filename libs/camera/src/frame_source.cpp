#include "rosa/camera/frame_source.h"

namespace rosa::camera {

Frame FrameSource::frameExposedAfter(TimePoint t, Duration timeout, int* dropped) {
    // Generous bound: at 5 fps and a few buffered frames this is seconds of frames.
    constexpr int kMaxDropped = 64;
    for (int skipped = 0; skipped <= kMaxDropped; ++skipped) {
        Frame frame = nextFrame(timeout);
        if (frame.exposureStart() >= t) {
            if (dropped)
                *dropped = skipped;
            return frame;
        }
    }
    throw CameraError(description() + ": no frame exposed after the requested time in " +
                      std::to_string(kMaxDropped) + " frames (is the camera's clock sane?)");
}

}  // namespace rosa::camera
