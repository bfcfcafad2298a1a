#pragma once
// The one way a route is run, stop by stop: `rosa mission` (runMission) and the LED
// Tracker's "Drive route" both use it (docs/tracking.md, "The mission"). At each stop:
// drive the rover there (face-and-drive), point the PTU at the first stop (as the operator
// does before tracking starts), track and localize it (when the middle LED is not in view,
// point at the planned stop and track once more), and publish the fix through the hub
// (rosad's modes 6 and 7 close their loop on it). A drive the rover refuses or fails is
// recorded and the stop is still tracked where the rover stands; the route goes on, unless
// the rover was stopped by someone else (another hub client's stop): then the route ends
// and foreignStop() says who.
//
// What differs between its users are hooks: progress in words, cancellation (the LED
// Tracker's Stop key and PTU take-over), and what to do with each finished stop (the
// mission's ground truth and report line; the window's fix rows and overlays). Every hook
// is called on the thread that runs the route.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rosa/calib/calibration.h"
#include "rosa/core/clock.h"
#include "rosa/marker_client/link.h"
#include "rosa/mission/routes.h"
#include "rosa/mobility_client/mobility_client.h"
#include "rosa/ptu/driver.h"
#include "rosa/tracking/tracker.h"

namespace rosa::hub {
class Client;
}

namespace rosa::mission {

enum class RouteStep {
    Driving,      // the drive to the stop was sent
    DriveFailed,  // the rover refused it or did not get there (`detail` says why)
    Tracking,     // tracking at the stop
    Reaiming,     // the middle LED was not in view: pointing at the planned stop, again
};

struct RouteProgress {
    int index = 0;  // the stop's number along the route, from 1
    int count = 0;  // the route's stops
    Stop stop;
    RouteStep step = RouteStep::Driving;
    std::string detail;  // DriveFailed: the reason
    // "stop 2/3 (2) at (-2000, 0) mm"
    std::string head() const;
    // head() and the step: "...: driving", "...: drive failed: <why>", "...: tracking",
    // "...: not in view; pointing at the planned stop".
    std::string text() const;
};

// One stop as the runner finished it.
struct StopOutcome {
    int index = 0;  // from 1 along the route; 0 for a stop tracked outside a route
    Stop stop;
    std::string drive;         // the rover's reason on arrival, or "drive failed: <why>"
    bool driveFailed = false;  // refused, stopped early, or the link went silent
    tracking::StopRecord record;
    bool fixPublished = false;  // the hub took the fix (false when !record.ok or no hub)
};

struct RouteRunnerSettings {
    double cruiseMmS = 100;    // the drive's speed between stops
    double ledHeightMm = 250;  // where a planned stop's middle LED is expected, above ground
    Duration driveLimit = std::chrono::seconds(600);  // one drive, before it counts as failed
};

struct RouteHooks {
    std::function<void(const RouteProgress&)> progress;
    // Asked before each of the runner's steps, and by the tracker at each of its own (the
    // runner gives it to the tracker): true ends the route there. The stop under way is
    // dropped (no outcome, no fix); the rover is told to stop.
    std::function<bool()> cancelled;
    // Each stop once tracked and its fix published, before the next drive (the rover still
    // stands there): read ground truth, write a report line, add a window's rows.
    std::function<void(const StopOutcome&)> stopDone;
};

class RouteRunner {
  public:
    // `rover` may be null for trackHere() alone; `fixes` null: fixes are not published.
    // Borrows everything; the tracker's cancellation is set to hooks.cancelled.
    RouteRunner(const calib::Calibration& calibration, tracking::Tracker& tracker, ptu::Driver& ptu,
                mobility_client::MobilityLink* rover, hub::Client* fixes, Clock& clock,
                RouteRunnerSettings settings = {}, RouteHooks hooks = {});

    // Starts the rover's drive, runs every stop in order, stops the rover. Returns the stops
    // finished (all of them unless cancelled). std::invalid_argument without a rover link;
    // a PTU that fails throws (the rover is stopped first).
    std::vector<StopOutcome> run(const Route& route);

    // One stop where the rover stands now: tracked (with the same second try when
    // `plannedBaseMm` is given), its fix published, stopDone told. Empty when cancelled.
    std::optional<StopOutcome> trackHere(const std::optional<Eigen::Vector3d>& plannedBaseMm);

    // True when asked to end (hooks.cancelled) or when someone else stopped the rover.
    bool cancelled() const {
        return foreignStop_.has_value() || (hooks_.cancelled && hooks_.cancelled());
    }
    // Set when the rover was stopped by anyone but this runner (a stop command of another
    // hub client, seen in the drive's end or the rover's status): the route ends there, and
    // what stopped it is said ("the rover was stopped by intruder, not by the route").
    const std::optional<std::string>& foreignStop() const { return foreignStop_; }

  private:
    void say(const RouteProgress& progress) const;
    // Tracks (and tracks again after re-aiming); false when cancelled.
    bool track(StopOutcome& outcome, const std::optional<Eigen::Vector3d>& planned,
               const RouteProgress* progress);
    void aimAt(const Eigen::Vector3d& baseMm);
    void publish(StopOutcome& outcome);
    // Looks for a stop this runner did not send, in `text` and the rover's newest status.
    void checkForeignStop(const std::string& text);

    calib::Calibration calibration_;
    tracking::Tracker& tracker_;
    ptu::Driver& ptu_;
    mobility_client::MobilityLink* rover_;
    hub::Client* fixes_;
    Clock& clock_;
    RouteRunnerSettings settings_;
    RouteHooks hooks_;
    std::optional<std::string> foreignStop_;
};

}  // namespace rosa::mission
