#pragma once
// `rosa mission`: drives the simulated rover along a route with the drive modes, and at
// each stop tracks it with the PTU, localizes its LEDs, publishes the fix through the hub
// (rosad's modes 6 and 7 close their loop on it) and records the stop against the world's
// ground truth. docs/tracking.md.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rosa/calib/calibration.h"
#include "rosa/mission/routes.h"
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
    int localized() const;
    double worstErrorPercent() const;  // of range, over localized stops
};

using Progress = std::function<void(const std::string&)>;

// Runs the mission on a fresh simulated world. Throws for a world that does not start;
// a stop that fails is recorded with its error and the mission goes on.
MissionResult runMission(const MissionOptions& options, const Progress& progress = {});

// The physical floor of one stop's wall time: the frames it needed at the camera's rate,
// the LED commands on the marker board's 2400-baud line, and the PTU's travel.
double physicalFloorSeconds(const tracking::StopRecord& record, double fps, int exposures);

// report.json's document (docs/tracking.md, "The report").
nlohmann::json toJson(const MissionResult& result, const MissionOptions& options);
// Writes report.json, stops.csv, summary.html (and the capture sets) into a new folder.
void writeReport(const std::filesystem::path& dir, const MissionResult& result,
                 const MissionOptions& options);

}  // namespace rosa::mission
