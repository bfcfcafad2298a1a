#pragma once
// rosad's marker-board module (docs/rosad.md): MarkerCommand messages in, serial commands
// to the board out, the board's state published as MarkerState. Its config section:
//   "marker": {"enabled": true, "port": "/dev/rosa-marker", "baud": 2400,
//              "status_period_ms": 1000, "publish_period_ms": 1000,
//              "reply_timeout_ms": 400, "sim_faults": ""}
// With --sim it runs the board simulator on a pty of its own and drives that.

#include <memory>

#include <nlohmann/json.hpp>

#include "rosa/rosad/module.h"

namespace rosa::rosad_marker {

std::unique_ptr<rosad::Module> makeMarkerModule();
// The section's checks of start(), without a board: std::invalid_argument naming the key.
void checkMarkerConfig(const nlohmann::json& section);

}  // namespace rosa::rosad_marker
