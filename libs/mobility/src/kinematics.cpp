#include "rosa/mobility/kinematics.h"

#include <cmath>

namespace rosa::mobility {

Kinematics::Kinematics(const MobilityParameters& parameters) : parameters_(parameters) {
    parameters_.validate();
}

TrackSpeeds Kinematics::tracksFor(BodyVelocity body) const {
    return {body.forward_mm_s - body.omega_rad_s * parameters_.cm_to_left_track_mm,
            body.forward_mm_s + body.omega_rad_s * parameters_.cm_to_right_track_mm};
}

BodyVelocity Kinematics::bodyFor(TrackSpeeds ground) const {
    const double b = parameters_.track_baseline_mm;
    return {(ground.left_mm_s * parameters_.cm_to_right_track_mm +
             ground.right_mm_s * parameters_.cm_to_left_track_mm) /
                b,
            (ground.right_mm_s - ground.left_mm_s) / b};
}

TrackSpeeds Kinematics::tracksForTurn(double radius_mm, double omega_rad_s) const {
    return tracksFor({-omega_rad_s * radius_mm, omega_rad_s});
}

TrackSpeeds Kinematics::beltForGround(TrackSpeeds ground) const {
    return {ground.left_mm_s / (1.0 - parameters_.left_slip),
            ground.right_mm_s / (1.0 - parameters_.right_slip)};
}

TrackSpeeds Kinematics::groundForBelt(TrackSpeeds belt) const {
    return {belt.left_mm_s * (1.0 - parameters_.left_slip),
            belt.right_mm_s * (1.0 - parameters_.right_slip)};
}

bool Kinematics::isStraight(double radius_mm) const {
    if (!std::isfinite(radius_mm))
        return true;
    if (radius_mm == 0.0)
        return false;
    return std::abs(1.0 / radius_mm) < parameters_.infinite_radius_tolerance;
}

bool Kinematics::isZeroAngle(double angle_rad) const {
    return std::abs(angle_rad) < degToRad(parameters_.zero_angle_tolerance_deg);
}

Pose integrateArc(Pose pose, double ds_mm, double dtheta_rad) {
    // Chord of the arc: length ds * sinc(dtheta/2), along the mean heading.
    const double half = dtheta_rad / 2.0;
    const double chord = std::abs(half) < 1e-9 ? ds_mm : ds_mm * std::sin(half) / half;
    const double mean = pose.heading_rad + half;
    pose.x_mm += chord * std::cos(mean);
    pose.y_mm += chord * std::sin(mean);
    pose.heading_rad = wrapAngle(pose.heading_rad + dtheta_rad);
    return pose;
}

}  // namespace rosa::mobility
