#include "rosa/mission/route_runner.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rosa/hub/client.h"
#include "rosa/scene/renderer.h"
#include "rosa/tracking/fix.h"

namespace rosa::mission {

std::string RouteProgress::head() const {
    std::ostringstream s;
    s << "stop " << index << "/" << count << " (" << stop.label << ") at (" << std::lround(stop.xMm)
      << ", " << std::lround(stop.yMm) << ") mm";
    return s.str();
}

std::string RouteProgress::text() const {
    switch (step) {
        case RouteStep::Driving:
            return head() + ": driving";
        case RouteStep::DriveFailed:
            return head() + ": drive failed: " + detail;
        case RouteStep::Tracking:
            return head() + ": tracking";
        case RouteStep::Reaiming:
            return head() + ": not in view; pointing at the planned stop";
    }
    return head();
}

RouteRunner::RouteRunner(const calib::Calibration& calibration, tracking::Tracker& tracker,
                         ptu::Driver& ptu, mobility_client::MobilityLink* rover, hub::Client* fixes,
                         Clock& clock, RouteRunnerSettings settings, RouteHooks hooks)
    : calibration_(calibration),
      tracker_(tracker),
      ptu_(ptu),
      rover_(rover),
      fixes_(fixes),
      clock_(clock),
      settings_(settings),
      hooks_(std::move(hooks)) {
    if (hooks_.cancelled)
        tracker_.setCancellation(hooks_.cancelled);
}

void RouteRunner::say(const RouteProgress& progress) const {
    if (hooks_.progress)
        hooks_.progress(progress);
}

void RouteRunner::aimAt(const Eigen::Vector3d& baseMm) {
    const frames::PtuAngles a = scene::aimAt(calibration_, baseMm);
    ptu_.moveTo(std::clamp(a.panDeg, ptu_.panRange().min, ptu_.panRange().max),
                std::clamp(a.tiltDeg, ptu_.tiltRange().min, ptu_.tiltRange().max));
    ptu_.awaitMotion();
}

bool RouteRunner::track(StopOutcome& outcome, const std::optional<Eigen::Vector3d>& planned,
                        const RouteProgress* progress) {
    stereo::Predictions predicted;
    if (planned)
        predicted[rosa::Led::Middle] = *planned;
    const stereo::Predictions* expected = planned ? &predicted : nullptr;
    outcome.record = tracker_.trackStop(expected);
    if (cancelled())
        return false;
    if (!outcome.record.ok && planned &&
        outcome.record.error.find("not found") != std::string::npos) {
        // Lost from view: point at where the rover was sent, and track again.
        if (progress) {
            RouteProgress again = *progress;
            again.step = RouteStep::Reaiming;
            say(again);
        }
        aimAt(*planned);
        if (cancelled())
            return false;
        outcome.record = tracker_.trackStop(expected);
        if (cancelled())
            return false;
    }
    return true;
}

void RouteRunner::publish(StopOutcome& outcome) {
    const tracking::StopRecord& record = outcome.record;
    if (!record.ok || !fixes_)
        return;
    const TimePoint now = clock_.now();
    const double timeMs = std::chrono::duration<double, std::milli>(now.time_since_epoch()).count();
    std::optional<double> ageMs;
    if (auto it = record.litAt.find(rosa::Led::Middle); it != record.litAt.end())
        ageMs = std::clamp(toSeconds(now - it->second) * 1000, 0.0, 10000.0);
    outcome.fixPublished = tracking::publishFix(*fixes_, record.localization, timeMs, ageMs);
    if (!outcome.fixPublished)
        spdlog::warn("route: the hub did not take the fix of stop {}", outcome.index);
}

void RouteRunner::checkForeignStop(const std::string& text) {
    if (foreignStop_ || !rover_)
        return;
    // rosad says "stopped by <the sender's module name>" for a stop command. The runner sends
    // its own stop only when the route ends, so any other is someone else's.
    const std::string own = "stopped by " + rover_->client().hub().name();
    const auto foreign = [&own](const std::string& said) {
        const auto at = said.find("stopped by ");
        if (at == std::string::npos)
            return std::string();
        const std::string tail = said.substr(at);
        const bool ours = tail.compare(0, own.size(), own) == 0 &&
                          (tail.size() == own.size() || tail[own.size()] == ' ' ||
                           tail[own.size()] == ';' || tail[own.size()] == ',');
        return ours ? std::string() : tail;
    };
    std::string who = foreign(text);
    if (who.empty()) {
        if (const auto& status = rover_->client().status())
            who = foreign(status->last_stop_reason);
    }
    if (!who.empty()) {
        foreignStop_ = "the rover was " + who + ", not by the route; the route ends here";
        spdlog::warn("route: {}", *foreignStop_);
    }
}

std::vector<StopOutcome> RouteRunner::run(const Route& route) {
    if (!rover_)
        throw std::invalid_argument("running a route needs the rover's mobility link");
    rover_->start();
    // Whatever ends the route (the last stop, cancellation, a PTU that failed), the rover's
    // drive is ended too.
    struct StopRover {
        mobility_client::MobilityLink& rover;
        ~StopRover() {
            try {
                rover.stop();
            } catch (const std::exception& e) {
                spdlog::warn("route: stopping the rover: {}", e.what());
            }
        }
    } stopRover{*rover_};

    std::vector<StopOutcome> done;
    bool aimed = false;
    int index = 0;
    for (const Stop& stop : route.stops) {
        ++index;
        if (cancelled())
            break;
        RouteProgress progress;
        progress.index = index;
        progress.count = static_cast<int>(route.stops.size());
        progress.stop = stop;
        progress.step = RouteStep::Driving;
        say(progress);
        StopOutcome outcome;
        outcome.index = index;
        outcome.stop = stop;
        try {
            outcome.drive = rover_->drive({{"mode", "face"},
                                           {"x_mm", stop.xMm},
                                           {"y_mm", stop.yMm},
                                           {"speed_mm_s", settings_.cruiseMmS}},
                                          settings_.driveLimit);
        } catch (const std::exception& e) {
            outcome.driveFailed = true;
            outcome.drive = std::string("drive failed: ") + e.what();
            progress.detail = e.what();
        }
        checkForeignStop(outcome.drive);
        if (foreignStop_) {
            // Someone halted the rover: the stop is reported as it ended, and nothing more
            // is driven.
            progress.step = RouteStep::DriveFailed;
            progress.detail = *foreignStop_;
            say(progress);
            outcome.driveFailed = true;
            outcome.record.error = *foreignStop_;
            if (hooks_.stopDone)
                hooks_.stopDone(outcome);
            done.push_back(std::move(outcome));
            break;
        }
        if (cancelled())
            break;
        if (outcome.driveFailed) {
            progress.step = RouteStep::DriveFailed;
            say(progress);
        }
        const Eigen::Vector3d planned(stop.xMm, stop.yMm, settings_.ledHeightMm);
        if (!aimed) {  // the operator points the PTU at the first stop before tracking
            aimAt(planned);
            aimed = true;
        }
        progress.step = RouteStep::Tracking;
        progress.detail.clear();
        say(progress);
        if (!track(outcome, planned, &progress))
            break;
        publish(outcome);
        if (hooks_.stopDone)
            hooks_.stopDone(outcome);
        done.push_back(std::move(outcome));
        checkForeignStop({});  // a stop while tracking shows in the status
        if (foreignStop_)
            break;
    }
    return done;
}

std::optional<StopOutcome> RouteRunner::trackHere(
    const std::optional<Eigen::Vector3d>& plannedBaseMm) {
    if (cancelled())
        return std::nullopt;
    StopOutcome outcome;
    if (!track(outcome, plannedBaseMm, nullptr))
        return std::nullopt;
    publish(outcome);
    if (hooks_.stopDone)
        hooks_.stopDone(outcome);
    return outcome;
}

}  // namespace rosa::mission
