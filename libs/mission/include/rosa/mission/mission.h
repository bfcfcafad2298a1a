#pragma once
// `rosa mission`: drives the simulated rover along a route with the drive modes, and at
// each stop tracks it with the PTU, localizes its LEDs, publishes the fix through the hub
// (rosad's modes 6 and 7 close their loop on it) and records the stop against the world's
// ground truth. docs/tracking.md.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rosa/calib/calibration.h"
#include "rosa/mission/routes.h"
#include "rosa/scene/field.h"
#include "rosa/tracking/tracker.h"

namespace rosa::mission {

struct MissionOptions {
    Route route;
    calib::Calibration calibration;
    tracking::TrackerSettings tracker;
    double cruiseMmS = 100;  // driving speed between stops
    double cameraFps = 15;
    unsigned seed = 1;
    bool recordCaptureSets = true;             // each stop's frames into out/stops/NN
    std::optional<std::filesystem::path> out;  // the report folder (must not exist)
    // A field world (docs/simulation.md) rather than the nominal one; `calibration` stays
    // what the tracker uses.
    std::optional<scene::FieldEffects> field;
};

struct StopReport {
    int index = 0;
    std::string label;
    double plannedXMm = 0, plannedYMm = 0;
    Eigen::Vector3d trueBaseMm = Eigen::Vector3d::Zero();
    std::optional<Eigen::Vector3d> estimatedBaseMm;
    double errorMm = 0;
    double rangeMm = 0;
    std::optional<double> trueHeadingDeg, estimatedHeadingDeg;
    std::string drive;  // what the rover said when it arrived
    tracking::StopRecord record;
    double floorS = 0;  // the physical floor of the stop's wall time
};

struct MissionResult {
    std::string route;
    std::vector<StopReport> stops;
    double wallS = 0;  // the whole mission, clock time
    // Why the mission failed as a whole, empty if it did not: the rover stopped by anyone
    // but the mission (another hub client's stop command; the route ended there).
    std::string failure;
    int localized() const;
    double worstErrorPercent() const;  // of range, over localized stops
};

using Progress = std::function<void(const std::string&)>;
// Each stop as soon as it is done (the report writes as it goes: ReportWriter::addStop).
using StopSink = std::function<void(const StopReport&)>;

// Runs the mission on a fresh simulated world. Throws for a world that does not start;
// a stop that fails is recorded with its error and the mission goes on. The world's hub
// secret comes from the system's random source (randomSecret()).
MissionResult runMission(const MissionOptions& options, const Progress& progress = {},
                         const StopSink& stopDone = {});

// `bytes` bytes from the system's random source (getrandom), as hex: a secret nobody can
// compute from the seed, the pid or the time. Throws std::runtime_error if the system gives
// none (never falls back to a weaker source).
std::string randomSecret(std::size_t bytes = 32);

// The physical floor of one stop's wall time: the frames it needed at the camera's rate,
// the LED commands on the marker board's 2400-baud line, and the PTU's travel.
double physicalFloorSeconds(const tracking::StopRecord& record, double fps, int exposures);

// report.json's document (docs/tracking.md, "The report").
nlohmann::json toJson(const MissionResult& result, const MissionOptions& options);

// The report, written as the mission goes (docs/tracking.md, "The report"). The folder is
// checked and created before anything runs; each stop's capture set and report.json (with
// the stops so far) are written as each stop is done; summary.html, stops.csv and a last
// report.json at the end. report.json says "complete": true only when every file of the
// report was written; a file that could not be (a full disk, a quota) is listed under
// "unwritten" with the reason, and the report stays "complete": false.
class ReportWriter {
  public:
    // `dir` must not exist or be empty. Creates it and writes report.json (no stops,
    // "complete": false) to prove it can be written. std::runtime_error naming the folder.
    ReportWriter(std::filesystem::path dir, MissionOptions options);

    // Writes the stop's capture set (stops/stop-NN, when recorded) and report.json so far.
    // A write that fails is recorded, not thrown: the mission goes on.
    void addStop(const StopReport& stop);
    // A file of the report made elsewhere (the plots) that could not be written.
    void noteUnwritten(const std::string& file, const std::string& why);
    // stops.csv, summary.html, then report.json: "complete" when nothing is unwritten and
    // every write succeeded. Returns complete().
    bool finish(const MissionResult& result);

    bool complete() const { return complete_; }
    // "stops/stop-03: <why>", one a file or set that could not be written.
    const std::vector<std::string>& unwritten() const { return unwritten_; }
    const std::filesystem::path& dir() const { return dir_; }

  private:
    // Writes dir/name; a failure is recorded in unwritten() when `record`, logged otherwise.
    bool write(const std::string& name, const std::string& bytes, bool record = true);
    nlohmann::json document(const MissionResult& result, bool complete) const;

    std::filesystem::path dir_;
    MissionOptions options_;
    MissionResult sofar_;
    std::vector<std::string> unwritten_;
    std::vector<std::string> captureSets_;  // written, relative to dir_
    bool complete_ = false;
};

// The whole report of a finished mission into a new folder (ReportWriter, every stop, then
// finish()); std::runtime_error listing what could not be written when it is incomplete.
void writeReport(const std::filesystem::path& dir, const MissionResult& result,
                 const MissionOptions& options);

}  // namespace rosa::mission
