#include "rosa/camera/simulated_camera.h"

#include <cmath>

namespace rosa::camera {

SimulatedCamera::SimulatedCamera(capture::Camera which,
                                 std::shared_ptr<const scene::Renderer> renderer,
                                 WorldSampler& world, SimulatedCameraOptions options)
    : which_(which), renderer_(std::move(renderer)), world_(world), options_(options) {
    if (!(options_.framesPerSecond > 0 && options_.framesPerSecond <= 120) ||
        !(options_.latencyFrames >= 0 && options_.latencyFrames <= 10) ||
        !(options_.exposureFraction > 0 && options_.exposureFraction <= 1) ||
        options_.buffers < 1 || options_.buffers > 32) {
        throw std::invalid_argument(
            "simulated camera: fps in (0, 120], latency 0-10 frames, exposure fraction (0, 1], "
            "1-32 buffers");
    }
    period_ = fromSeconds(1.0 / options_.framesPerSecond);
    latency_ = fromSeconds(options_.latencyFrames / options_.framesPerSecond);
    exposure_ = fromSeconds(options_.exposureFraction / options_.framesPerSecond);
    origin_ = world_.clock().now();
}

std::string SimulatedCamera::description() const {
    return std::string("simulated ") + capture::toString(which_) + " camera (" +
           std::to_string(static_cast<int>(std::lround(options_.framesPerSecond))) + " fps)";
}

cv::Size SimulatedCamera::frameSize() const {
    return which_ == capture::Camera::Left ? renderer_->calibration().left.imageSize
                                           : renderer_->calibration().right.imageSize;
}

TimePoint SimulatedCamera::exposureEndOf(std::uint64_t k) const {
    return origin_ + period_ * static_cast<std::int64_t>(k);
}

std::uint64_t SimulatedCamera::awaitNext(Duration timeout) {
    if (unplugged_)
        throw CameraError(description() + ": the camera is gone (unplugged?)");
    Clock& clock = world_.clock();
    const TimePoint now = clock.now();
    // Frames that have arrived by now; the driver keeps the oldest `buffers` unread ones and
    // drops the rest while its queue is full.
    const double arrivedF = toSeconds(now - origin_ - latency_) / toSeconds(period_);
    const auto arrived = arrivedF < 1 ? 0 : static_cast<std::uint64_t>(std::floor(arrivedF));
    if (arrived >= nextToRead_ + static_cast<std::uint64_t>(options_.buffers)) {
        // The queue filled while nobody read. A V4L2 queue would still hold the first frames
        // after the last read; the world's history is bounded, so we hold the last
        // `buffers` that arrived instead: stale frames either way.
        nextToRead_ = arrived - static_cast<std::uint64_t>(options_.buffers) + 1;
    }
    const std::uint64_t k = nextToRead_;
    const TimePoint arrival = exposureEndOf(k) + latency_;
    if (arrival > now) {
        if (arrival - now > timeout)
            throw CameraError(description() + ": no frame within the time-out");
        clock.sleepFor(arrival - now);
    }
    if (unplugged_)
        throw CameraError(description() + ": the camera is gone (unplugged?)");
    return k;
}

Frame SimulatedCamera::render(std::uint64_t k) {
    const TimePoint end = exposureEndOf(k);
    const std::optional<WorldState> world = world_.over(end - exposure_, end);
    if (!world)
        throw CameraError(description() + ": the world's history no longer covers frame " +
                          std::to_string(k));
    Frame frame;
    frame.sequence = k;
    frame.exposureEnd = end;
    frame.exposure = exposure_;
    scene::RoverPose pose = world->rover;
    if (!world->roverPresent)
        pose.xMm = 1e6;  // nowhere to be seen
    frame.image = renderer_->render(
        which_, world->ptu, pose, world->leds,
        options_.seed * 1000003ULL + k * 2 + (which_ == capture::Camera::Left ? 0 : 1));
    return frame;
}

TimePoint SimulatedCamera::exposuresEndAfter(TimePoint t, int frames) const {
    // The first frame whose exposure starts at or after t: end_k - exposure >= t.
    const double k = std::ceil(toSeconds(t + exposure_ - origin_) / toSeconds(period_));
    const auto first = static_cast<std::uint64_t>(std::max(1.0, k));
    return exposureEndOf(first + static_cast<std::uint64_t>(std::max(1, frames)) - 1);
}

Frame SimulatedCamera::nextFrame(Duration timeout) {
    const std::uint64_t k = awaitNext(timeout);
    Frame frame = render(k);
    nextToRead_ = k + 1;
    return frame;
}

Frame SimulatedCamera::frameExposedAfter(TimePoint t, Duration timeout, int* dropped) {
    int skipped = 0;
    for (;;) {
        const std::uint64_t k = awaitNext(timeout);
        if (exposureEndOf(k) - exposure_ >= t) {
            Frame frame = render(k);
            nextToRead_ = k + 1;
            if (dropped)
                *dropped = skipped;
            return frame;
        }
        nextToRead_ = k + 1;
        ++skipped;
    }
}

}  // namespace rosa::camera
