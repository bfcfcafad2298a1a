#include "rosa/camera/simulated_camera.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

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
    const scene::WebcamEffects& w = options_.webcam;
    if (w.jpegQuality < 0 || w.jpegQuality > 100 ||
        !(w.lateProbability >= 0 && w.lateProbability <= 0.5) ||
        !(w.lateMaxFrames >= 0 && w.lateMaxFrames <= 3) ||
        !(w.dropProbability >= 0 && w.dropProbability <= 0.5) ||
        !(w.timestampJitterMs >= 0 && w.timestampJitterMs <= 10)) {
        throw std::invalid_argument(
            "simulated camera: JPEG quality 0-100, late probability 0-0.5 and at most 3 "
            "frames, drop probability 0-0.5, timestamp jitter 0-10 ms");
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

TimePoint SimulatedCamera::arrivalOf(std::uint64_t k) const {
    const scene::WebcamEffects& w = options_.webcam;
    TimePoint arrival = exposureEndOf(k) + latency_;
    if (w.lateProbability > 0) {
        // A late frame holds up those behind it (the queue is in order): lateness is at most
        // 3 periods, so the three frames before k are all that can.
        for (std::uint64_t j = k > 3 ? k - 3 : 1; j <= k; ++j) {
            const TimePoint a =
                exposureEndOf(j) + latency_ + fromSeconds(w.latenessFrames(j) * toSeconds(period_));
            arrival = std::max(arrival, a);
        }
    }
    return arrival;
}

TimePoint SimulatedCamera::stampOf(std::uint64_t k) const {
    const double jitter = options_.webcam.jitterMs(k);
    return jitter == 0 ? exposureEndOf(k) : exposureEndOf(k) + fromSeconds(jitter / 1000);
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
    std::uint64_t k = nextToRead_;
    while (options_.webcam.dropped(k))
        ++k;  // never arrives
    const TimePoint arrival = options_.webcam.any() ? arrivalOf(k) : exposureEndOf(k) + latency_;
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
    const scene::WebcamEffects& w = options_.webcam;
    if (w.any()) {
        frame.exposureEnd = stampOf(k);
        if (w.motionBlur) {
            // The image's motion over the exposure: where a far point on the optical axis
            // at mid-exposure is at the exposure's start and end.
            const Eigen::Isometry3d mid = renderer_->cameraToBase(which_, world->ptu);
            const Eigen::Vector3d far = mid * Eigen::Vector3d(0, 0, 1e5);
            const auto& m = which_ == capture::Camera::Left ? renderer_->calibration().left
                                                            : renderer_->calibration().right;
            const Eigen::Vector2d p0 =
                m.projectIdeal(renderer_->cameraToBase(which_, world->ptuStart).inverse() * far);
            const Eigen::Vector2d p1 =
                m.projectIdeal(renderer_->cameraToBase(which_, world->ptuEnd).inverse() * far);
            frame.image = motionBlur(frame.image, p1 - p0);
        }
        if (w.jpegQuality > 0)
            frame.image = jpegRoundTrip(frame.image, w.jpegQuality);
    }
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
        // What the driver knows of a frame is its stamp (a field camera's is jittered).
        if (stampOf(k) - exposure_ >= t) {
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

cv::Mat jpegRoundTrip(const cv::Mat& image, int quality) {
    if (quality < 1 || quality > 100)
        throw std::invalid_argument("JPEG quality must be 1..100");
    std::vector<uchar> bytes;
    if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}))
        throw std::runtime_error("JPEG encoding failed");
    cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    if (decoded.empty() || decoded.size() != image.size() || decoded.type() != image.type())
        throw std::runtime_error("JPEG decoding failed");
    return decoded;
}

cv::Mat motionBlur(const cv::Mat& image, const Eigen::Vector2d& shiftPx) {
    const double length = shiftPx.norm();
    if (!(length >= 0.5))
        return image;
    // Bounded: at the PTU-46-70's top speed (37 deg/s) a 15 fps exposure smears ~30 px.
    const Eigen::Vector2d s = length > 200 ? Eigen::Vector2d(shiftPx * (200 / length)) : shiftPx;
    const int half =
        static_cast<int>(std::ceil(std::max(std::fabs(s.x()), std::fabs(s.y())) / 2)) + 1;
    cv::Mat kernel(2 * half + 1, 2 * half + 1, CV_32F, cv::Scalar(0));
    const int samples = std::max(2, static_cast<int>(std::ceil(s.norm() * 4)));
    for (int i = 0; i < samples; ++i) {
        // Bilinear deposit of each point of the segment.
        const double f = (i + 0.5) / samples - 0.5;
        const double x = half + f * s.x(), y = half + f * s.y();
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        kernel.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
        kernel.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
        kernel.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
        kernel.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
    }
    kernel /= cv::sum(kernel)[0];
    cv::Mat out;
    cv::filter2D(image, out, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    return out;
}

}  // namespace rosa::camera
