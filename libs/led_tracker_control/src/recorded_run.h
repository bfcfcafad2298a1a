#pragma once
// "Recorded run": a capture set (docs/capture-format.md) replayed as both lander cameras
// and the marker board they saw, so the tracker runs its whole procedure on recorded
// frames. The board keeps when each LED state began, and a frame shows the state of the
// moment its exposure began, as a real camera would: the tracker's pipelining (the next
// LED switched on while the previous state's frames are still read) sees the frames it
// would have seen live, not the state at the time of reading.

#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "rosa/camera/frame_source.h"
#include "rosa/capture/capture_set.h"
#include "rosa/marker_client/link.h"

namespace rosa::led_tracker_control {

class RecordedBoard final : public marker_client::MarkerLink {
  public:
    explicit RecordedBoard(const Clock& clock) : clock_(clock) {}
    using marker_client::MarkerLink::forget;
    // The LEDs lit at `t` (the newest state that began at or before it).
    std::vector<rosa::Led> litAt(TimePoint t) const;

  protected:
    void apply(rosa::Led led, bool on, std::optional<int> brightness) override;

  private:
    struct Change {
        TimePoint at;
        std::array<bool, kLedCount> lit{};
    };
    const Clock& clock_;
    mutable std::mutex mutex_;
    std::deque<Change> history_;  // oldest first, at most kHistory entries
    static constexpr std::size_t kHistory = 64;
};

class RecordedCamera final : public camera::FrameSource {
  public:
    // Throws CameraError when the set holds no all-off frame of `which`.
    RecordedCamera(capture::CaptureSet set, capture::Camera which,
                   std::shared_ptr<const RecordedBoard> board, const Clock& clock);
    std::string description() const override;
    cv::Size frameSize() const override { return set_.manifest.imageSize; }
    double framesPerSecond() const override { return 15.0; }
    camera::Frame nextFrame(Duration timeout) override;
    // A frame whose exposure begins at `t` (or right after the previous one, if later),
    // showing the LEDs lit at its start. Answers at once (a recording does not wait).
    camera::Frame frameExposedAfter(TimePoint t, Duration timeout, int* dropped) override;

  private:
    capture::CaptureSet set_;
    capture::Camera which_;
    std::shared_ptr<const RecordedBoard> board_;
    const Clock& clock_;
    std::uint64_t sequence_ = 0;
    TimePoint cursor_{};  // where the previous frame's exposure ended
};

}  // namespace rosa::led_tracker_control
