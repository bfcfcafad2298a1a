#pragma once
// Plain values shared by the rover's mobility and the ground: poses, track speeds, body
// velocities, the tether's geofence.
//
// Conventions (thesis Figure 20, docs/mobility.md):
//  - rover frame: origin at the centre of gravity (CG), +Y forward, +X to the right;
//  - global frame: millimetres; heading is the angle of the rover's +Y axis from the global
//    +X axis, counter-clockwise positive (the lander's base frame uses the same rule);
//    the frame fixed on the rover before it moves is the global frame with heading 90 deg;
//  - a positive turn radius puts the turn centre on the rover's right, a negative one on
//    its left; a positive angular speed is counter-clockwise seen from above.

#include <cmath>

namespace rosa::mobility {

constexpr double kPi = 3.14159265358979323846;
inline double degToRad(double deg) {
    return deg * kPi / 180.0;
}
inline double radToDeg(double rad) {
    return rad * 180.0 / kPi;
}
// Wraps an angle in radians to (-pi, pi].
inline double wrapAngle(double rad) {
    double a = std::fmod(rad + kPi, 2.0 * kPi);
    if (a <= 0.0)
        a += 2.0 * kPi;
    return a - kPi;
}

struct Pose {
    double x_mm = 0.0;
    double y_mm = 0.0;
    double heading_rad = kPi / 2.0;  // +Y of the start frame
};

// Speeds of the two tracks along the rover's +Y, mm/s. Positive drives forward.
struct TrackSpeeds {
    double left_mm_s = 0.0;
    double right_mm_s = 0.0;
};

// The CG's forward speed (mm/s, along +Y) and the heading rate (rad/s, CCW positive).
struct BodyVelocity {
    double forward_mm_s = 0.0;
    double omega_rad_s = 0.0;
};

// The tether's reach around the lander. rosad centres it on the site origin (the foot of
// the lander's mast, docs/site-frame.md); the centre stays a field for the library's tests.
struct Geofence {
    double centre_x_mm = 0.0;
    double centre_y_mm = 0.0;
    double reach_mm = 15000.0;  // how far the tether lets the rover work, (0, 100000]
};

}  // namespace rosa::mobility
