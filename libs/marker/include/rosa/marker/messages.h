#pragma once
// The marker board's hub messages (docs/marker-protocol.md, "Through the hub"): the
// payloads of majors MarkerCommand and MarkerState, JSON text. Shared by the rosad marker
// module and Marker Control; no hub code here.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rosa/marker/protocol.h"

namespace rosa::marker {

// Minor types of rosa::msg::MarkerCommand (ground -> rosad).
enum CommandMinor : std::uint16_t {
    kSetLed = 1,      // {"id": 7, "led": "rear", "on": true, "brightness": 128}
    kQueryBoard = 2,  // {"id": 8} or empty: answered with a kCommandResult carrying the state
};
// Minor types of rosa::msg::MarkerState (rosad -> ground).
enum StateMinor : std::uint16_t {
    kBoardState = 1,     // published: {"board": "ok", "port": ..., "leds": {...}}
    kCommandResult = 2,  // unicast to the commander: {"id": 7, "ok": true, "leds": {...}}
};

// {"rear": {"on": false, "brightness": 0}, "middle": ..., "front": ...}
nlohmann::json ledsToJson(const BoardState& state);
// The inverse; std::invalid_argument naming the missing or bad field.
BoardState ledsFromJson(const nlohmann::json& leds);

// One request to the board, from the hub or from Marker Control.
struct BoardRequest {
    enum class Kind { Set, Query };
    Kind kind = Kind::Query;
    std::uint64_t id = 0;           // chosen by the requester, echoed in the result
    Led led = Led::Rear;            // Set only
    std::optional<int> brightness;  // applied first, so "on" lights at the new level
    std::optional<bool> on;
    std::string requester;  // the hub module to answer (rosad), empty otherwise
};

// A kSetLed or kQueryBoard payload. std::invalid_argument naming what is wrong.
BoardRequest parseBoardRequest(std::uint16_t minor, const std::string& payload);
std::string encodeBoardRequest(const BoardRequest& request);  // the payload

// What the board did, or what became of it.
struct BoardEvent {
    enum class Kind { Result, State };
    Kind kind = Kind::State;
    // Result: the request it answers; ok, or the reason it failed.
    std::uint64_t id = 0;
    std::string requester;
    bool ok = true;
    std::string error;
    // State (and a successful Result): the board's LEDs. boardOk false: not reachable.
    bool boardOk = false;
    std::string port;
    BoardState leds;
};

// kBoardState / kCommandResult payloads and their inverse (std::invalid_argument).
std::string encodeBoardEvent(const BoardEvent& event);
BoardEvent parseBoardEvent(std::uint16_t minor, const std::string& payload);

}  // namespace rosa::marker
