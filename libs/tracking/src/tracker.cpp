#include "rosa/tracking/tracker.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rosa::tracking {

namespace {

using Stopwatch = std::chrono::steady_clock;

double msSince(Stopwatch::time_point t0) {
    return std::chrono::duration<double, std::milli>(Stopwatch::now() - t0).count();
}

std::string fmt1(double v) {
    std::ostringstream out;
    out.setf(std::ios::fixed);
    out.precision(2);
    out << v;
    return out.str();
}

// A frame of a state that ended past the next switch (beyond the stamp margin): the pair
// may be retaken (Tracker::takeOrRetake).
class Refused : public camera::CameraError {
  public:
    using camera::CameraError::CameraError;
};

}  // namespace

void TrackerSettings::validate() const {
    follow.validate();
    if (maxFollowSteps < 1 || maxFollowSteps > 50)
        throw std::invalid_argument("tracker: max follow steps must be 1..50");
    if (exposures < 1 || exposures > 32)
        throw std::invalid_argument("tracker: exposures must be 1..32");
    if (initialBrightness < 1 || initialBrightness > 255)
        throw std::invalid_argument("tracker: the initial brightness must be 1..255");
    if (!(weakContrast > 0 && weakContrast < 1e6))
        throw std::invalid_argument("tracker: the weak-contrast level must be positive");
    if (!(stampJitterMs >= 0 && stampJitterMs <= 10))
        throw std::invalid_argument("tracker: the stamp jitter must be 0..10 ms");
    if (maxRetakes < 0 || maxRetakes > 10)
        throw std::invalid_argument("tracker: the retakes per stop must be 0..10");
}

Tracker::Tracker(const calib::Calibration& calibration, camera::FrameSource& left,
                 camera::FrameSource& right, ptu::Driver& ptu, marker_client::MarkerLink& marker,
                 Clock& clock, TrackerSettings settings)
    : calibration_(calibration),
      left_(left),
      right_(right),
      ptu_(ptu),
      marker_(marker),
      clock_(clock),
      settings_(settings),
      localizer_(calibration, settings.localizer) {
    settings_.validate();
    // 3 sigma of the stamp jitter, at most a tenth of the shorter frame period (so at most
    // a tenth of an exposure can be of the other state).
    const double fps = std::max(left_.framesPerSecond(), right_.framesPerSecond());
    if (!(fps > 0 && std::isfinite(fps)))
        throw std::invalid_argument("tracker: the cameras' frame rate must be positive");
    stampMargin_ =
        std::min(fromSeconds(3 * settings_.stampJitterMs / 1000), fromSeconds(0.1 / fps));
    if (stampMargin_ < Duration::zero())
        stampMargin_ = Duration::zero();
}

int Tracker::brightnessFor(rosa::Led led, std::optional<double> rangeMm) const {
    const int bin = rangeMm ? static_cast<int>(std::clamp(*rangeMm / 1000.0, 0.0, 100.0)) : -1;
    auto it = brightness_.find({led, bin});
    if (it != brightness_.end())
        return it->second;
    // Nothing learnt at this range: the nearest range learnt, else the start level.
    int best = settings_.initialBrightness, bestDistance = 1000;
    for (const auto& [key, level] : brightness_) {
        if (key.first == led && std::abs(key.second - bin) < bestDistance) {
            bestDistance = std::abs(key.second - bin);
            best = level;
        }
    }
    return best;
}

void Tracker::learnBrightness(rosa::Led led, std::optional<double> rangeMm,
                              const stereo::LedResult& result, int used) {
    if (!settings_.adaptBrightness)
        return;
    const int bin = rangeMm ? static_cast<int>(std::clamp(*rangeMm / 1000.0, 0.0, 100.0)) : -1;
    int level = used;
    if (result.saturated) {
        level = std::max(8, used / 2);
    } else if (result.ok) {
        const double contrast = std::min(result.left.contrast, result.right.contrast);
        if (contrast < settings_.weakContrast)
            level = std::min(255, used * 2);
    } else if (result.left.status == leds::DetectionStatus::NoBlob ||
               result.right.status == leds::DetectionStatus::NoBlob) {
        level = std::min(255, used * 2);
    }
    brightness_[{led, bin}] = level;
}

void Tracker::switchLed(rosa::Led led, bool on, int brightness, StopTimings& timings,
                        TimePoint& switched) {
    const TimePoint t0 = clock_.now();
    marker_.setLed(led, on, brightness);
    switched = clock_.now();
    timings.ledSwitchingS += toSeconds(switched - t0);
}

void Tracker::awaitExposures(TimePoint switched, StopTimings& timings) {
    const TimePoint t0 = clock_.now();
    const TimePoint done = std::max(left_.exposuresEndAfter(switched, settings_.exposures),
                                    right_.exposuresEndAfter(switched, settings_.exposures));
    if (done > t0)
        clock_.sleepFor(done - t0);
    timings.framesS += toSeconds(clock_.now() - t0);
}

Tracker::Pair Tracker::takePair(TimePoint after, StopTimings& timings,
                                std::optional<TimePoint> before) {
    const TimePoint t0 = clock_.now();
    Pair pair;
    for (int i = 0; i < settings_.exposures; ++i) {
        int droppedLeft = 0, droppedRight = 0;
        // The first exposure must begin after the switch, as stamped: no margin on this side
        // (a source with exact stamps, a replay, shows the state before the switch in a frame
        // begun before it). A good frame stamped early is skipped; the pair may then be
        // refused below and retaken.
        camera::Frame l = left_.frameExposedAfter(after, settings_.frameTimeout, &droppedLeft);
        camera::Frame r = right_.frameExposedAfter(after, settings_.frameTimeout, &droppedRight);
        if (before &&
            (l.exposureEnd > *before + stampMargin_ || r.exposureEnd > *before + stampMargin_)) {
            const Duration over = std::max(l.exposureEnd, r.exposureEnd) - *before;
            throw Refused("a frame of the state ended after the next LED switch began (by " +
                          fmt1(toSeconds(over) * 1000) + " ms, the stamp margin is " +
                          fmt1(toSeconds(stampMargin_) * 1000) +
                          " ms: a dropped or late frame, or the cameras ran slower than their "
                          "frame rate?)");
        }
        if (i == 0)
            pair.midExposure = l.exposureStart();
        if (i + 1 == settings_.exposures)
            pair.midExposure += (l.exposureEnd - pair.midExposure) / 2;
        pair.left.push_back(l.image);
        pair.right.push_back(r.image);
        timings.framesDropped += droppedLeft + droppedRight;
        timings.framesUsed += 2;
    }
    timings.framesS += toSeconds(clock_.now() - t0);
    return pair;
}

void Tracker::switchState(const LitState& from, const LitState& to, StopTimings& timings,
                          TimePoint& switched) {
    if (from.led && from.led != to.led)
        switchLed(*from.led, false, -1, timings, switched);
    if (to.led)
        switchLed(*to.led, true, to.level, timings, switched);
    switched = clock_.now();
}

Tracker::Pair Tracker::takeOrRetake(const LitState& state, TimePoint after, TimePoint before,
                                    const LitState& current, TimePoint& switched,
                                    StopTimings& timings) {
    try {
        return takePair(after, timings, before);
    } catch (const Refused& e) {
        if (retakesLeft_ <= 0)
            throw camera::CameraError(std::string(e.what()) + "; no retake left (" +
                                      std::to_string(settings_.maxRetakes) + " per stop)");
        --retakesLeft_;
        ++timings.retakes;
        spdlog::info("tracker: retaking a pair: {}", e.what());
        note("retake: " + std::string(state.led ? rosa::ledName(*state.led) : "background") +
             " pair");
        // Not pipelined: nothing switches until the pair is read.
        TimePoint from{};
        switchState(current, state, timings, from);
        Pair pair = takePair(from, timings);
        switchState(state, current, timings, switched);
        return pair;
    }
}

StopRecord Tracker::trackStop(const stereo::Predictions* predicted) {
    StopRecord record;
    StopTimings& t = record.timings;
    const TimePoint start = clock_.now();
    // The marker line's figures of this stop, whichever way it ends.
    const std::uint64_t commandsBefore = marker_.boardCommands();
    const std::uint64_t bytesBefore = marker_.lineBytes();
    const auto countLink = [&] {
        t.ledCommands = static_cast<int>(marker_.boardCommands() - commandsBefore);
        t.ledLineBytes = static_cast<int>(marker_.lineBytes() - bytesBefore);
    };
    std::optional<double> rangeMm;
    if (predicted) {
        auto it = predicted->find(rosa::Led::Middle);
        if (it != predicted->end())
            rangeMm = it->second.head<2>().norm();
    }
    retakesLeft_ = settings_.maxRetakes;
    try {
        record.before = ptu_.position();
        TimePoint switched{};
        // Background, then the middle LED alone.
        note("all LEDs off");
        {
            const TimePoint a0 = clock_.now();
            marker_.allOff();
            switched = clock_.now();
            t.ledSwitchingS += toSeconds(switched - a0);
        }
        note("background pair");
        // Pipelined: the middle LED goes on as soon as the background frames are exposed;
        // they are read while the command is on the line.
        const TimePoint backgroundFrom = switched;
        awaitExposures(backgroundFrom, t);
        const TimePoint middleSwitch = clock_.now();
        const int middleLevel = brightnessFor(rosa::Led::Middle, rangeMm);
        switchLed(rosa::Led::Middle, true, middleLevel, t, switched);
        const LitState off{}, middleLit{rosa::Led::Middle, middleLevel};
        Pair background = takeOrRetake(off, backgroundFrom, middleSwitch, middleLit, switched, t);
        note("middle LED lit");
        Pair middle = takePair(switched, t);
        bool middleOn = true;
        ptu::Angles at = record.before;

        // Follow until the middle LED is inside the safe zone of the left image.
        for (int step = 0;; ++step) {
            const auto d0 = Stopwatch::now();
            const leds::Detection d =
                leds::detectLed(background.left, middle.left, settings_.localizer.detector);
            t.detectionMs += msSince(d0);
            if (!d.ok()) {
                record.error = std::string("the middle LED was not found in the left image: ") +
                               leds::toString(d.status) +
                               (d.message.empty() ? "" : " (" + d.message + ")");
                marker_.allOff();
                record.timings.wallS = toSeconds(clock_.now() - start);
                countLink();
                return record;
            }
            if (step == 0)
                record.middleBefore = cv::Point2d(d.centroid.x, d.centroid.y);
            cv::Point2d aim = d.centroid;
            if (settings_.centreBothImages) {
                const auto r0 = Stopwatch::now();
                const leds::Detection r =
                    leds::detectLed(background.right, middle.right, settings_.localizer.detector);
                t.detectionMs += msSince(r0);
                if (r.ok())
                    aim = (d.centroid + r.centroid) * 0.5;
            }
            const auto p0 = Stopwatch::now();
            const FollowStep move = followStep(aim, settings_.follow);
            t.planningMs += msSince(p0);
            if (move.inside() || step >= settings_.maxFollowSteps ||
                (settings_.oneStepPerStop && step >= 1)) {
                break;
            }
            // Clamp to what the PTU may do; a target beyond a limit goes to the limit, said.
            const ptu::AngleRange panRange = ptu_.panRange(), tiltRange = ptu_.tiltRange();
            double pan = at.panDeg + move.panMoveDeg, tilt = at.tiltDeg + move.tiltMoveDeg;
            std::string limit;
            if (pan < panRange.min || pan > panRange.max) {
                limit = "pan " + fmt1(pan) + " deg is beyond the limit [" + fmt1(panRange.min) +
                        ", " + fmt1(panRange.max) + "]";
                pan = std::clamp(pan, panRange.min, panRange.max);
            }
            if (tilt < tiltRange.min || tilt > tiltRange.max) {
                limit += std::string(limit.empty() ? "" : "; ") + "tilt " + fmt1(tilt) +
                         " deg is beyond the limit [" + fmt1(tiltRange.min) + ", " +
                         fmt1(tiltRange.max) + "]";
                tilt = std::clamp(tilt, tiltRange.min, tiltRange.max);
            }
            if (!limit.empty()) {
                record.limit = limit;
                spdlog::warn("tracker: {}: moving to the limit only", limit);
            }
            if (std::abs(pan - at.panDeg) < 0.01 && std::abs(tilt - at.tiltDeg) < 0.01)
                break;  // already at the limit: nothing left to do
            note("following: pan " + fmt1(pan - at.panDeg) + ", tilt " + fmt1(tilt - at.tiltDeg));
            if (!middleOn) {  // lit again for the look after the move
                switchLed(rosa::Led::Middle, true, middleLevel, t, switched);
                middleOn = true;
            }
            const TimePoint m0 = clock_.now();
            ptu_.moveTo(pan, tilt);
            ptu_.awaitMotion();
            at = ptu_.position();
            t.ptuTravelS += toSeconds(clock_.now() - m0);
            record.panMoveDeg += move.panMoveDeg;
            record.tiltMoveDeg += move.tiltMoveDeg;
            ++record.followSteps;
            // The view moved: the lit pair at once (the LED is on), then the background.
            const TimePoint litFrom = clock_.now();
            awaitExposures(litFrom, t);
            const TimePoint offSwitch = clock_.now();
            switchLed(rosa::Led::Middle, false, -1, t, switched);
            middleOn = false;
            middle = takeOrRetake(middleLit, litFrom, offSwitch, off, switched, t);
            background = takePair(switched, t);
            if (!record.limit.empty())
                break;
        }
        record.after = ptu_.position();

        // Each LED alone: the middle one is lit now.
        std::map<rosa::Led, Pair> lit;
        lit[rosa::Led::Middle] = middle;
        record.brightness[rosa::Led::Middle] = middleLevel;
        // A follow step that ended on a limit left the middle LED off with the last lit
        // pair taken: that pair and background are the ones to localize.
        if (middleOn)
            switchLed(rosa::Led::Middle, false, -1, t, switched);
        // Pipelined as above: each switch goes out once the state before is exposed, and
        // that state's frames are read while the command is on the line.
        std::optional<std::pair<rosa::Led, TimePoint>> pending;
        const auto finishPending = [&](TimePoint nextSwitch, const LitState& now) {
            if (pending) {
                const LitState was{pending->first, record.brightness[pending->first]};
                lit[pending->first] =
                    takeOrRetake(was, pending->second, nextSwitch, now, switched, t);
            }
            pending.reset();
        };
        for (rosa::Led led : {rosa::Led::Rear, rosa::Led::Front}) {
            const int level = brightnessFor(led, rangeMm);
            if (pending)
                awaitExposures(pending->second, t);
            const TimePoint switchStart = clock_.now();
            if (pending)
                switchLed(pending->first, false, -1, t, switched);
            switchLed(led, true, level, t, switched);
            note(std::string(rosa::ledName(led)) + " LED lit");
            record.brightness[led] = level;
            finishPending(switchStart, LitState{led, level});
            pending = std::pair{led, switched};
        }
        awaitExposures(pending->second, t);
        const TimePoint lastSwitch = clock_.now();
        switchLed(pending->first, false, -1, t, switched);
        finishPending(lastSwitch, off);

        // The capture set of this stop, as a recording would hold it.
        capture::CaptureSet& set = record.captureSet;
        set.manifest.imageSize = left_.frameSize();
        set.manifest.panDeg = record.after.panDeg;
        set.manifest.tiltDeg = record.after.tiltDeg;
        const auto add = [&set](capture::Camera camera, std::vector<rosa::Led> on,
                                const std::vector<cv::Mat>& images) {
            for (std::size_t i = 0; i < images.size(); ++i) {
                capture::Frame f;
                f.camera = camera;
                f.lit = on;
                f.file = std::string(capture::toString(camera)) + "-" +
                         (on.empty() ? std::string("off") : rosa::ledName(on.front())) + "-" +
                         std::to_string(i) + ".png";
                set.manifest.frames.push_back(f);
                set.images.push_back(images[i]);
            }
        };
        add(capture::Camera::Left, {}, background.left);
        add(capture::Camera::Right, {}, background.right);
        for (const auto& [led, pair] : lit) {
            record.litAt[led] = pair.midExposure;
            add(capture::Camera::Left, {led}, pair.left);
            add(capture::Camera::Right, {led}, pair.right);
        }
        note("localizing");
        const auto l0 = Stopwatch::now();
        record.localization = localizer_.localize(set, predicted);
        t.localizationMs = msSince(l0);
        for (const auto& [led, result] : record.localization.leds) {
            learnBrightness(led, rangeMm, result, record.brightness[led]);
        }
        const auto& middleResult = record.localization.leds[rosa::Led::Middle];
        if (middleResult.ok) {
            record.leftAfter =
                cv::Point2d(middleResult.left.centroid.x, middleResult.left.centroid.y);
            record.rightAfter =
                cv::Point2d(middleResult.right.centroid.x, middleResult.right.centroid.y);
        }
        record.ok = record.localization.positionOk;
        if (!record.ok)
            record.error = "the middle LED was not localized: " + middleResult.error;
        note(record.ok ? "fix" : "no fix: " + record.error);
    } catch (const std::exception& e) {
        record.ok = false;
        record.error = e.what();
        if (observer_)  // not note(): a cancelled stop must not throw again here
            observer_("failed: " + record.error);
    }
    t.wallS = toSeconds(clock_.now() - start);
    countLink();
    return record;
}

}  // namespace rosa::tracking
