#pragma once
// The sane ranges of everything rosad takes in (commands, fixes, poses, configuration).
// A value outside them, or not finite, is refused with a reason naming the field; nothing
// is clamped. docs/safety.md ("Input limits") lists them with their reasons.

#include <optional>
#include <string>

namespace rosa::mobility::limits {

// Site-frame coordinates (poses, fixes, targets, the geofence centre): the rover works
// within 15 m of the lander, so anything beyond 100 m is a wrong number, not a place.
constexpr double kMaxCoordinate_mm = 100000.0;
constexpr double kMaxHeading_deg = 360.0;     // |heading| of a pose or fix
constexpr double kMaxSpeed_mm_s = 10000.0;    // |speed| fields of a command (the real limit
                                              // is max_track_speed_mm_s, 300 by default)
constexpr double kMinMotion_mm_s = 1.0;       // the fastest track of modes 1-5, the cruise of 6, 7
constexpr double kMaxDistance_mm = 100000.0;  // mode 3
constexpr double kMaxRadius_mm = 1e8;         // modes 4, 5, 7 (beyond 1e6 mm is straight
                                              // at the default tolerance)
constexpr double kMaxOmega_deg_s = 360.0;     // modes 4, 5, 7
constexpr double kMinOmega_deg_s = 0.1;       // below it nothing would turn
constexpr double kMaxAngle_deg = 3600.0;      // mode 5: ten turns
constexpr double kMaxResidual_px = 1000.0;    // a fix's reprojection residual
constexpr double kMaxTrackSpeedLimit_mm_s = 10000.0;  // max_track_speed_mm_s setting
constexpr double kMaxArrivalTolerance_mm = 1000.0;
constexpr double kMinArrivalTolerance_mm = 1.0;

// Empty when `value` is finite and |value| <= max; otherwise "NAME is V: it must be ...".
std::string outOfRange(const char* name, double value, double max, const char* unit);
// Empty when the pose is finite and inside the ranges above (heading optional: a
// one-LED fix has none); otherwise the first field that is not.
std::string poseProblem(double x_mm, double y_mm, std::optional<double> heading_rad);

}  // namespace rosa::mobility::limits
