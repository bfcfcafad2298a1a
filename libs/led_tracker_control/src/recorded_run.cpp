#include "recorded_run.h"

#include <algorithm>

namespace rosa::led_tracker_control {

void RecordedBoard::apply(rosa::Led led, bool on, std::optional<int> /*brightness*/) {
    std::lock_guard lock(mutex_);
    Change change;
    if (!history_.empty())
        change.lit = history_.back().lit;
    change.lit[static_cast<std::size_t>(led)] = on;
    change.at = clock_.now();
    history_.push_back(change);
    while (history_.size() > kHistory)
        history_.pop_front();
}

std::vector<rosa::Led> RecordedBoard::litAt(TimePoint t) const {
    std::lock_guard lock(mutex_);
    // The newest change at or before t; before the first one every LED is off.
    const Change* state = nullptr;
    for (const Change& c : history_)
        if (c.at <= t)
            state = &c;
    std::vector<rosa::Led> out;
    if (state)
        for (rosa::Led led : kAllLeds)
            if (state->lit[static_cast<std::size_t>(led)])
                out.push_back(led);
    return out;
}

RecordedCamera::RecordedCamera(capture::CaptureSet set, capture::Camera which,
                               std::shared_ptr<const RecordedBoard> board, const Clock& clock)
    : set_(std::move(set)), which_(which), board_(std::move(board)), clock_(clock) {
    if (set_.exposures(which_, {}).empty())
        throw camera::CameraError(description() + ": the set has no all-off frame of this camera");
}

std::string RecordedCamera::description() const {
    return std::string("recorded ") + capture::toString(which_) + " camera";
}

camera::Frame RecordedCamera::nextFrame(Duration timeout) {
    return frameExposedAfter(clock_.now() - fromSeconds(1.0 / framesPerSecond()), timeout, nullptr);
}

camera::Frame RecordedCamera::frameExposedAfter(TimePoint t, Duration /*timeout*/, int* dropped) {
    if (dropped)
        *dropped = 0;
    const Duration exposure = fromSeconds(1.0 / framesPerSecond());
    const TimePoint start = std::max(t, cursor_);
    const std::vector<rosa::Led> lit = board_->litAt(start);
    const capture::Exposures off = set_.exposures(which_, {});
    cv::Mat whole = cv::Mat::zeros(set_.manifest.imageSize, CV_8U);
    off.images[sequence_ % off.images.size()].copyTo(whole(off.region));
    if (!lit.empty()) {
        const capture::Exposures on = set_.exposures(which_, lit);
        if (on.empty())
            throw camera::CameraError(description() + ": the set has no frame with these LEDs lit");
        on.images[sequence_ % on.images.size()].copyTo(whole(on.region));
    }
    camera::Frame frame;
    frame.image = whole;
    frame.exposure = exposure;
    frame.exposureEnd = start + exposure;
    frame.sequence = ++sequence_;
    cursor_ = frame.exposureEnd;
    return frame;
}

}  // namespace rosa::led_tracker_control
