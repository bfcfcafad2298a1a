#pragma once
// The tracking procedure at one stop of the rover (thesis chapter 5; docs/tracking.md):
// every LED off and the background pair; the middle LED alone and its pair; while the
// middle LED lies outside the safe zone of the left image, a follow step of the PTU (never
// past a limit) and the pair again; then each LED alone, and the three localized in the
// base frame. Every frame used was exposed wholly after the LED switch it depends on.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rosa/calib/calibration.h"
#include "rosa/camera/frame_source.h"
#include "rosa/capture/capture_set.h"
#include "rosa/core/clock.h"
#include "rosa/marker_client/link.h"
#include "rosa/ptu/driver.h"
#include "rosa/stereo/localizer.h"
#include "rosa/tracking/follow.h"

namespace rosa::tracking {

struct TrackerSettings {
    FollowSettings follow;
    // The thesis made one follow step per stop; by default we step until the LED is in.
    bool oneStepPerStop = false;
    // Follow the mean of the middle LED's left and right image positions (when the right
    // camera sees it too), so both images hold it near their centre; the thesis followed
    // the left image alone (false).
    bool centreBothImages = true;
    int maxFollowSteps = 6;
    // Successive exposures of each state (averaged: noise / sqrt(n)).
    int exposures = 1;
    stereo::LocalizerSettings localizer;
    // Marker-board brightness: start level, and whether to adapt it per LED and range
    // (down when the blob saturates, up when it is weak).
    int initialBrightness = 255;
    bool adaptBrightness = true;
    double weakContrast = 25;  // peak over noise below this: the LED is weak
    Duration frameTimeout = std::chrono::seconds(3);
    // The cameras' timestamp jitter, sigma in ms (USB webcam frames are stamped about 1 ms
    // off their true exposure end). The stamp margin is 3 sigma (99.7 % of a normal jitter),
    // at most a tenth of the shorter frame period: a frame whose stamped exposure reaches
    // past the next LED switch by more than the margin is refused; within it, the excess is
    // taken for stamp noise. 0..10 ms; 0: no margin. (A frame must still be stamped as
    // begun after its own switch: a replay's exact stamps would show the state before.)
    double stampJitterMs = 1.0;
    // Retakes per stop of a state's frame pair that was refused (a dropped frame, a late
    // stamp past the margin, a camera behind its rate): the state is set again and its pair
    // taken with no switch pending, then the procedure goes on. When none is left, the stop
    // fails with the refusal's reason. 0..10.
    int maxRetakes = 3;
    void validate() const;  // std::invalid_argument naming the bad value
};

// Where the time of one stop went.
struct StopTimings {
    // Computation (this process's own work), milliseconds.
    double detectionMs = 0;     // the follow loop's detections
    double localizationMs = 0;  // detection + triangulation of the three LEDs
    double planningMs = 0;
    // Waiting for the hardware, seconds of the clock's time.
    double ledSwitchingS = 0;
    double framesS = 0;
    double ptuTravelS = 0;
    double wallS = 0;
    int framesUsed = 0;
    int framesDropped = 0;  // stale frames skipped after a switch
    int retakes = 0;        // frame pairs refused and taken again (TrackerSettings::maxRetakes)
    int ledCommands = 0;    // board commands sent (levels and on/off)
    int ledLineBytes = 0;   // their bytes and the replies' on the 2400-baud line
    double computeMs() const { return detectionMs + localizationMs + planningMs; }
};

// One stop, with the thesis's columns (Appendix B) and ours.
struct StopRecord {
    bool ok = false;
    std::string error;                        // why, when !ok
    std::optional<cv::Point2d> middleBefore;  // middle LED in the left image, before following
    ptu::Angles before, after;                // PTU angles read back
    double panMoveDeg = 0, tiltMoveDeg = 0;   // the follow movements in total
    int followSteps = 0;
    std::string limit;  // non-empty: a PTU limit stopped the following (what and where)
    std::optional<cv::Point2d> leftAfter, rightAfter;  // middle LED after, both images
    std::map<rosa::Led, int> brightness;               // the level each LED was lit at
    // The middle of the exposures each LED was localized from (the rover may be driving:
    // the three LEDs are seen at different times).
    std::map<rosa::Led, TimePoint> litAt;
    stereo::Localization localization;
    capture::CaptureSet captureSet;  // the frames localized, with the PTU angles
    StopTimings timings;
};

class Tracker {
  public:
    Tracker(const calib::Calibration& calibration, camera::FrameSource& left,
            camera::FrameSource& right, ptu::Driver& ptu, marker_client::MarkerLink& marker,
            Clock& clock = SteadyClock::instance(), TrackerSettings settings = {});

    // Tracks and localizes once. `predicted`: where the LEDs are expected (base frame), to
    // choose between candidate blobs and the brightness by range; may be null.
    StopRecord trackStop(const stereo::Predictions* predicted = nullptr);

    // Told each step in words ("background", "middle LED lit", "following: pan -3.2",
    // "fix"), for a window or a log.
    void setObserver(std::function<void(const std::string&)> observer) {
        observer_ = std::move(observer);
    }
    // Asked at each step: true ends the stop there (the record's error says it was
    // stopped; the caller switches the LEDs off). For a window's Stop key.
    void setCancellation(std::function<bool()> cancelled) { cancelled_ = std::move(cancelled); }
    const TrackerSettings& settings() const { return settings_; }
    // The stamp margin in use: 3 sigma of TrackerSettings::stampJitterMs, at most a tenth of
    // the shorter frame period of the two cameras.
    Duration stampMargin() const { return stampMargin_; }
    // The remembered brightness of `led` for a range (1 m bins).
    int brightnessFor(rosa::Led led, std::optional<double> rangeMm) const;

  private:
    struct Pair {
        std::vector<cv::Mat> left, right;
        TimePoint midExposure{};  // of the exposures taken
    };
    // The LEDs lit in one state of the procedure: none (background) or one, at a level.
    struct LitState {
        std::optional<rosa::Led> led;
        int level = -1;
    };
    // `exposures` frames of each camera exposed wholly after `after` and, when given,
    // ended by `before` (the next switch began then: a later frame would mix two states)
    // within the stamp margin. Throws Refused when a frame ends past that.
    Pair takePair(TimePoint after, StopTimings& timings,
                  std::optional<TimePoint> before = std::nullopt);
    // takePair(after, before) of the state `state`, which `current` has followed since
    // `switched`; when refused and a retake is left, `state` is set again, its pair taken
    // with no switch pending, and `current` set back (`switched` then says when).
    Pair takeOrRetake(const LitState& state, TimePoint after, TimePoint before,
                      const LitState& current, TimePoint& switched, StopTimings& timings);
    // From the LEDs of `from` to those of `to`; `switched` says when `to` began.
    void switchState(const LitState& from, const LitState& to, StopTimings& timings,
                     TimePoint& switched);
    // Waits until both cameras have exposed the frames of a state lit at `switched`, so the
    // next switch can go out while those frames are still on their way.
    void awaitExposures(TimePoint switched, StopTimings& timings);
    void switchLed(rosa::Led led, bool on, int brightness, StopTimings& timings,
                   TimePoint& switched);
    void note(const std::string& step) {
        if (observer_)
            observer_(step);
        if (cancelled_ && cancelled_())
            throw std::runtime_error("tracking stopped by the operator at: " + step);
    }
    void learnBrightness(rosa::Led led, std::optional<double> rangeMm,
                         const stereo::LedResult& result, int used);

    calib::Calibration calibration_;
    camera::FrameSource& left_;
    camera::FrameSource& right_;
    ptu::Driver& ptu_;
    marker_client::MarkerLink& marker_;
    Clock& clock_;
    TrackerSettings settings_;
    stereo::Localizer localizer_;
    Duration stampMargin_{};  // TrackerSettings::stampJitterMs, bounded by the frame periods
    int retakesLeft_ = 0;     // of this stop
    std::map<std::pair<rosa::Led, int>, int> brightness_;  // (LED, range bin) -> level
    std::function<void(const std::string&)> observer_;
    std::function<bool()> cancelled_;  // setCancellation()
};

}  // namespace rosa::tracking
