#pragma once
// The rover side of the mobility messages: everything of rosa/mobility_protocol/messages.h
// (ids, payloads, decoders) plus the one encoder that needs the engine, its status.

#include <nlohmann/json.hpp>

#include "rosa/mobility/engine.h"
#include "rosa/mobility_protocol/messages.h"

namespace rosa::mobility::protocol {

// The status document (docs/mobility.md "Hub messages"); the engine's state goes on the
// wire as its name (toString(Engine::State)).
nlohmann::json statusToJson(const EngineStatus& status, const Geofence& geofence);

}  // namespace rosa::mobility::protocol
