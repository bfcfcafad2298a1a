#pragma once
// The rover daemon's mobility module: runs the track drives (simulated with --sim, the
// SocketCAN motor controllers otherwise) through rosa::mobility::MobilityEngine, takes
// MobilityCommand / KeepAlive / Localization messages, publishes MobilityStatus at a steady
// rate and a MobilityReply for every command. docs/mobility.md and docs/safety.md.

#include <memory>

#include "rosa/rosad/module.h"

namespace rosa::rosad_mobility {

std::unique_ptr<rosad::Module> makeMobilityModule();

}  // namespace rosa::rosad_mobility
