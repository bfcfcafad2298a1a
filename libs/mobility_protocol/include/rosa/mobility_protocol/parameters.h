#pragma once
// The rover's mobility parameters (thesis Figure 23) and acceleration settings (Figure 24,
// defined by this suite), with validation that names what is wrong.

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

namespace rosa::mobility {

class InvalidParameter : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// Defaults are Figure 23's.
struct MobilityParameters {
    double track_baseline_mm = 340.0;     // distance between the track midlines
    double cm_to_left_track_mm = 175.0;   // CG to the left track's midline
    double cm_to_right_track_mm = 165.0;  // CG to the right track's midline
    double left_slip = 0.0;               // [0, 1): ground speed = belt speed * (1 - slip)
    double right_slip = 0.0;
    double zero_angle_tolerance_deg = 0.05;   // angles below this count as zero
    double infinite_radius_tolerance = 1e-6;  // curvatures |1/R| (1/mm) below this: straight
    double minimum_turn_radius_mm = 0.0;      // |R| below this is refused; mode 7's default
    int speed_samples = 5;                    // samples of the average speed

    static constexpr double kMaxBaseline_mm = 10000.0;  // a 10 m rover is a wrong number

    // Throws InvalidParameter naming the first wrong field, its value and the rule.
    void validate() const;
};

// Per-track ramp limits applied to every commanded speed change (Figure 24).
// Units: mm/s^2 of track (ground) speed. "acceleration" applies while a track's speed
// magnitude grows or its direction reverses, "deceleration" while it shrinks toward zero
// (every stop, including watchdog and geofence stops, uses the deceleration).
struct AccelerationSettings {
    double left_acceleration_mm_s2 = 200.0;
    double left_deceleration_mm_s2 = 400.0;
    double right_acceleration_mm_s2 = 200.0;
    double right_deceleration_mm_s2 = 400.0;

    static constexpr double kMaximum_mm_s2 = 2000.0;  // the motors' own limit (sim and AVR)
    static constexpr double kMinimum_mm_s2 = 10.0;    // from 300 mm/s a stop takes 30 s
    void validate() const;
};

// JSON with the field names above. fromJson starts from `base` (fields not given keep its
// values), rejects unknown keys and wrong types, and validates the result.
nlohmann::json toJson(const MobilityParameters& p);
nlohmann::json toJson(const AccelerationSettings& a);
MobilityParameters parametersFromJson(const nlohmann::json& j, MobilityParameters base = {});
AccelerationSettings accelerationsFromJson(const nlohmann::json& j, AccelerationSettings base = {});

}  // namespace rosa::mobility
