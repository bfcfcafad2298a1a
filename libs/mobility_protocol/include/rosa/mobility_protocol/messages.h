#pragma once
// The mobility messages on the hub: minor types and JSON payloads of the majors
// MobilityCommand, MobilityStatus, MobilityReply and KeepAlive (rosa/core/message_types.h).
// docs/mobility.md ("Hub messages") documents every field.
//
// Ground -> rover: MobilityCommand and KeepAlive, unicast to the rover daemon.
// Rover -> ground: MobilityStatus and MobilityReply, published (never blocking the rover);
// a reply names the module whose command it answers ("to") and its "command_id".

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "rosa/mobility_protocol/parameters.h"
#include "rosa/mobility_protocol/types.h"

namespace rosa::mobility::protocol {

// Keep-alives are due this often while a client drives the rover: well inside the
// watchdog's default 1000 ms (rosad's watchdog_timeout_ms), so one lost keep-alive is not
// a stop.
constexpr std::chrono::milliseconds kKeepAlivePeriod{200};
// rosad publishes a status every status_period_ms (100 by default, at most 5000).
constexpr std::chrono::milliseconds kStatusPeriod{100};

enum CommandMinor : std::uint16_t {
    Start = 1,             // {"command_id"}
    Stop = 2,              // {"command_id"}: handled the moment it is read, never queued
    Drive = 3,             // {"command_id", "mode", ...the mode's fields (DriveCommand)}
    SetParameters = 4,     // {"command_id", "parameters": {...}}: idle only
    SetAccelerations = 5,  // {"command_id", "accelerations": {...}}: idle only
    GetConfig = 6,         // {"command_id"}: answered with a Config reply
    SetPose = 7,           // {"command_id", "x_mm", "y_mm", "heading_deg"}: idle only
    Relocalize = 8,        // {"command_id"}: the next fix is taken however far it jumps
};

enum StatusMinor : std::uint16_t { StatusReport = 1 };

enum ReplyMinor : std::uint16_t {
    Accepted = 1,  // the command was taken
    Refused = 2,   // not taken: "reason"
    Done = 3,      // a motion ended as asked: "reason" says how ("reached the target ...")
    Stopped = 4,   // a motion ended early: "reason" (operator, watchdog, geofence, fault ...)
    Config = 5,    // {"parameters", "accelerations", "geofence", "watchdog_timeout_ms" (a
                   //  number, or "off"), "fix_sources"}
};

enum KeepAliveMinor : std::uint16_t { Alive = 1 };

const char* commandName(std::uint16_t minor);  // "start", "stop", "drive", ...
const char* replyName(std::uint16_t minor);    // "accepted", "refused", ...

// The status document decoded on the ground side.
struct Status {
    Pose pose;
    TrackSpeeds track_speeds;
    double speed_mm_s = 0;
    double average_speed_mm_s = 0;
    std::string state;
    std::string mode;  // empty when none
    std::optional<std::uint64_t> command_id;
    std::optional<std::pair<double, double>> target;
    std::string position_source;
    double distance_from_lander_mm = 0;
    Geofence geofence;
    std::string last_stop_reason;
    std::string fault;
};
// Throws std::invalid_argument naming the missing or wrong field.
Status statusFromJson(const nlohmann::json& j);

struct Reply {
    std::uint16_t minor = 0;
    std::string to;  // the module the reply is for
    std::uint64_t command_id = 0;
    std::string command;  // "drive", "stop", ...
    std::string reason;
    nlohmann::json body;  // the whole document
};
Reply replyFromJson(std::uint16_t minor, const nlohmann::json& j);

// The Config reply's body: what the rover runs with.
struct RoverConfig {
    MobilityParameters parameters;
    AccelerationSettings accelerations;
    Geofence geofence;
    std::optional<std::uint64_t> watchdog_timeout_ms;  // absent when off (or not sent)
    bool watchdog_off = false;                         // "watchdog_timeout_ms": "off"
};
// Throws std::invalid_argument (InvalidParameter) naming the wrong field.
RoverConfig configFromJson(const nlohmann::json& j);

// A localization fix (major Localization), in the site frame (docs/site-frame.md): the
// lander's base frame, origin on the ground at the foot of the mast, Z up, heading
// counter-clockwise from +X. The tracker sends
//   {"frame": "site", "x_mm", "y_mm", "z_mm", "heading_deg" (absent when only one LED was
//    found), "time_ms", "residual_px"}
// and the older forms are still taken (also site frame): {"x_mm", "y_mm", "heading_deg"}
// and the `rosa localize --json` document {"rover": {"base_mm": [x, y, z], "heading_deg"}}.
struct LocalizationFix {
    double x_mm = 0.0;
    double y_mm = 0.0;
    std::optional<double> z_mm;
    std::optional<double> heading_rad;  // wrapped to (-pi, pi]
    std::optional<double> time_ms;      // when the tracker took the frames (its clock)
    // How long before sending the frames were exposed (the tracker's own duration, so no
    // clock sync is needed): rosad carries the fix forward by its odometry since then.
    std::optional<double> age_ms;
    std::optional<double> residual_px;
};
// Throws std::invalid_argument naming the field that is missing, not a finite number, out
// of its range (rosa/mobility_protocol/limits.h: |x|, |y|, |z| <= 100 m, |heading| <= 360 deg,
// residual in [0, 1000] px, time >= 0), or a frame other than "site".
LocalizationFix localizationFromJson(const nlohmann::json& j);

}  // namespace rosa::mobility::protocol
