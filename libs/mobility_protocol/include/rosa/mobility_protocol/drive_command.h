#pragma once
// A drive command in one of the seven drive modes (thesis section 3.2), as the ground
// sends it and the rover takes it: the values, their ranges and their JSON.
// docs/mobility.md explains each mode with its conventions and a diagram.

#include <nlohmann/json.hpp>

#include <optional>
#include <stdexcept>
#include <string>

#include "rosa/mobility_protocol/limits.h"

namespace rosa::mobility {

enum class DriveMode {
    Basic = 1,             // left and right track speeds, until stopped
    Straight = 2,          // one speed, forward (>0) or backward (<0), until stopped
    StraightDistance = 3,  // speed (its sign: direction) and a distance (absolute value)
    Turn = 4,              // circle of signed radius at signed angular speed, until stopped
    TurnAngle = 5,         // as Turn, stopping after |angle|
    ArcTo = 6,             // to a global point along the arc tangent to the heading
    FacePoint = 7,         // turn to face (or turn the tail to) a point, then drive to it
};

const char* toString(DriveMode mode);  // "basic", "straight", ... (the JSON names)

struct DriveCommand {
    DriveMode mode = DriveMode::Basic;
    double left_mm_s = 0.0;    // 1
    double right_mm_s = 0.0;   // 1
    double speed_mm_s = 0.0;   // 2, 3 signed; 6, 7 magnitude of the cruise speed
    double distance_mm = 0.0;  // 3 (absolute value used)
    double radius_mm = 0.0;    // 4, 5 signed: > 0 turns right, < 0 left
    double omega_deg_s = 0.0;  // 4, 5 signed: > 0 counter-clockwise; 7 turn rate magnitude
    double angle_deg = 0.0;    // 5 (absolute value used)
    double x_mm = 0.0;         // 6, 7: target in the global frame
    double y_mm = 0.0;
    std::optional<double> face_radius_mm;  // 7: turn radius; empty = minimum turn radius
    bool tail_first = false;               // 7: the tail faces the target; drive backward

    static constexpr double kDefaultCruise_mm_s = 100.0;
    static constexpr double kDefaultFaceOmega_deg_s = 20.0;
};

class InvalidCommand : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// Empty when every field is finite and within its range (rosa/mobility_protocol/limits.h), else
// the first field that is not, named.
std::string rangeProblem(const DriveCommand& command);

// {"mode": "turn_angle", "radius_mm": 500, "omega_deg_s": -10, "angle_deg": 90} ...
// (docs/mobility.md lists the fields of each mode). Throws InvalidCommand naming the field.
DriveCommand driveCommandFromJson(const nlohmann::json& j);
nlohmann::json toJson(const DriveCommand& command);

}  // namespace rosa::mobility
