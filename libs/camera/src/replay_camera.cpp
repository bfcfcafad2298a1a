#include "rosa/camera/replay_camera.h"

namespace rosa::camera {

ReplayCamera::ReplayCamera(capture::CaptureSet set, capture::Camera which, LitLeds litNow,
                           Clock& clock)
    : set_(std::move(set)), which_(which), litNow_(std::move(litNow)), clock_(clock) {}

std::string ReplayCamera::description() const {
    return std::string("replayed ") + capture::toString(which_) + " camera";
}

Frame ReplayCamera::nextFrame(Duration timeout) {
    (void)timeout;
    std::vector<rosa::Led> lit = litNow_();
    const capture::Exposures off = set_.exposures(which_, {});
    if (off.empty())
        throw CameraError(description() + ": the set has no all-off frame of this camera");
    cv::Mat whole = cv::Mat::zeros(set_.manifest.imageSize, CV_8U);
    off.images[sequence_ % off.images.size()].copyTo(whole(off.region));
    if (!lit.empty()) {
        const capture::Exposures on = set_.exposures(which_, lit);
        if (on.empty())
            throw CameraError(description() + ": the set has no frame with these LEDs lit");
        on.images[sequence_ % on.images.size()].copyTo(whole(on.region));
    }
    Frame frame;
    frame.image = whole;
    frame.exposure = fromSeconds(1.0 / framesPerSecond());
    // Replay answers at once: the frame shows the state asked for, so it ends "now".
    frame.exposureEnd = clock_.now() + frame.exposure;
    frame.sequence = ++sequence_;
    return frame;
}

}  // namespace rosa::camera
