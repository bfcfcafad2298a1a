#pragma once
// The suite's hub message major types, in one place so that no two modules collide.
// Minor types and payloads are defined, and documented, by the module that owns the major
// type (docs/hub-protocol.md lists them all).

#include <cstdint>

namespace rosa::msg {

enum Major : std::uint16_t {
    HubControl = 1,         // reserved for the hub itself (pings, service discovery)
    MarkerCommand = 100,    // ground -> rosad marker module: LED on/off/brightness, status query
    MarkerState = 101,      // rosad marker module -> subscribers: the board's state
    MobilityCommand = 200,  // ground -> rosad mobility module: drive modes, stop, parameters
    MobilityStatus = 201,   // rosad mobility module -> subscribers: pose, speeds, state
    MobilityReply = 202,    // rosad mobility module -> the commanding module: accepted/refused/done
    KeepAlive = 203,        // ground -> rosad: the ground link is alive (watchdog)
    CameraCommand = 300,    // ground -> rosad camera module: start/stop
    CameraImage = 301,      // rosad camera module -> subscribers: JPEG frames (latest-only)
    Localization = 400,     // LED tracker -> subscribers: rover position from the lander's stereo
};

}  // namespace rosa::msg
