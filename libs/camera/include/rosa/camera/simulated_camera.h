#pragma once
// One of the lander's two webcams, simulated: frames at a fixed rate (15 or 30 fps) from the
// moment it is opened, each integrating the world over its exposure, delivered one to two
// frames late, at most `buffers` of them queued (a reader that pauses gets the oldest
// first, as from a V4L2 driver), rendered by rosa::scene::Renderer with its sensor noise
// and 8-bit clipping (a full-brightness LED close to the lander saturates).

#include <atomic>
#include <memory>

#include <Eigen/Core>

#include "rosa/camera/frame_source.h"
#include "rosa/camera/world_sampler.h"
#include "rosa/capture/capture_set.h"
#include "rosa/scene/renderer.h"

namespace rosa::camera {

struct SimulatedCameraOptions {
    double framesPerSecond = 15.0;
    // From the end of the exposure to the frame's arrival (USB transfer, the driver).
    double latencyFrames = 1.5;
    // Of the frame period: a webcam in a dim lobby exposes for most of it.
    double exposureFraction = 0.9;
    int buffers = 4;
    std::uint64_t seed = 1;
    // A field world's webcam (scene/field.h): JPEG round trip, blur while the PTU moves,
    // late and dropped frames, jittered timestamps. Default: none (the nominal camera).
    scene::WebcamEffects webcam;
};

// The webcam effects on one image, for the simulated camera and its tests.
// JPEG round trip at `quality` (1..100).
cv::Mat jpegRoundTrip(const cv::Mat& image, int quality);
// Linear motion blur: the image averaged along the segment from -shift/2 to +shift/2 (px);
// a shift under 0.5 px returns the image unchanged.
cv::Mat motionBlur(const cv::Mat& image, const Eigen::Vector2d& shiftPx);

class SimulatedCamera final : public FrameSource {
  public:
    SimulatedCamera(capture::Camera which, std::shared_ptr<const scene::Renderer> renderer,
                    WorldSampler& world, SimulatedCameraOptions options = {});

    std::string description() const override;
    cv::Size frameSize() const override;
    double framesPerSecond() const override { return options_.framesPerSecond; }
    Frame nextFrame(Duration timeout) override;
    // Drops the stale frames unrendered (rendering is the simulation's cost, not the
    // camera's): the frames dropped and the time they take are those of a webcam.
    Frame frameExposedAfter(TimePoint t, Duration timeout, int* dropped = nullptr) override;
    // Exact: the camera's frame phase is known.
    TimePoint exposuresEndAfter(TimePoint t, int frames) const override;

    // Makes the camera fail (tests: an unplugged camera): every read throws.
    void unplug() { unplugged_ = true; }

  private:
    TimePoint exposureEndOf(std::uint64_t k) const;
    // When frame k arrives (field: late frames hold up the ones behind them).
    TimePoint arrivalOf(std::uint64_t k) const;
    // The exposure end frame k is stamped with (field: jittered).
    TimePoint stampOf(std::uint64_t k) const;
    // The frame to read next, waiting for it to arrive; adjusts for a full queue.
    std::uint64_t awaitNext(Duration timeout);
    Frame render(std::uint64_t k);

    capture::Camera which_;
    std::shared_ptr<const scene::Renderer> renderer_;
    WorldSampler& world_;
    SimulatedCameraOptions options_;
    Duration period_;
    Duration latency_;
    Duration exposure_;
    TimePoint origin_;
    std::uint64_t nextToRead_ = 1;  // frame k ends its exposure at origin_ + k periods
    std::atomic<bool> unplugged_{false};
};

}  // namespace rosa::camera
