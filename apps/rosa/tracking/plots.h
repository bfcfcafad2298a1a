#pragma once
// The mission report's plots (PNG, drawn offscreen with Qt Charts): the route seen from
// above with the true and estimated positions, the error against range (thesis Figures
// 62-63), the pan and tilt along the route (Figures 76-77).

#include <filesystem>
#include <vector>

#include "rosa/mission/mission.h"

namespace rosa::cli {

// Writes top-down.png, error-vs-range.png and pan-tilt.png into `dir`; returns their names.
std::vector<std::string> writeMissionPlots(const std::filesystem::path& dir,
                                           const mission::MissionResult& result);

}  // namespace rosa::cli
