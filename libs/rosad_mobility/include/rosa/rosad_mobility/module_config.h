#pragma once
// The mobility module's configuration section (docs/mobility.md, "Daemon configuration"),
// parsed with clear errors; exposed for tests and `rosad --help`-style documentation.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "rosa/mobility/engine.h"
#include "rosa/mobility/simulated_track_drive.h"
#include "rosa/mobility/socketcan_track_drive.h"

namespace rosa::rosad_mobility {

struct MobilityModuleConfig {
    mobility::EngineConfig engine;
    Duration status_period = std::chrono::milliseconds(100);
    mobility::SimulationConfig simulation;  // --sim
    mobility::SocketCanConfig can;          // real hardware
    // The hub modules whose Localization fixes rosad takes ("fix_sources"); a fix from any
    // other module is refused. The default: the lander's localizers the suite runs, the
    // mission's tracker (libs/mission) and the LED Tracker window (libs/led_tracker_control).
    std::vector<std::string> fix_sources{"lander-tracker", "led-tracker"};
};

// Throws std::invalid_argument naming the key and what is wrong with it.
MobilityModuleConfig parseMobilityConfig(const nlohmann::json& section);

}  // namespace rosa::rosad_mobility
