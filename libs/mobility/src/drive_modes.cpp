#include "rosa/mobility/drive_modes.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rosa::mobility {
namespace {

constexpr double kDt = 0.02;  // the path prediction's time step, s
constexpr double kPredictionLimit_s = 900.0;
constexpr double kCreep_mm_s = 15.0;  // the slowest a distance profile goes
constexpr double kCreep_rad_s = 1.0 * kPi / 180.0;
constexpr double kBrakeMargin = 0.8;       // profiles brake at 80 % of the ramp's limit
constexpr double kPassedMargin_mm = 50.0;  // remaining path growing this much: target passed

std::string mm(double v) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(v == std::floor(v) ? 0 : 1);
    s << v;
    return s.str() + " mm";
}

// Target in the frame of a rover at `pose` (x right, y forward).
void targetInRoverFrame(const Pose& pose, double x, double y, double& tx, double& ty) {
    const double dx = x - pose.x_mm;
    const double dy = y - pose.y_mm;
    tx = dx * std::sin(pose.heading_rad) - dy * std::cos(pose.heading_rad);
    ty = dx * std::cos(pose.heading_rad) + dy * std::sin(pose.heading_rad);
}

Pose reversed(Pose pose) {
    pose.heading_rad = wrapAngle(pose.heading_rad + kPi);
    return pose;
}

}  // namespace

MotionController::MotionController(const MobilityParameters& parameters,
                                   const AccelerationSettings& accel, const MotionLimits& limits)
    : kinematics_(parameters), accel_(accel), limits_(limits) {
    accel_.validate();
}

double MotionController::brake(double remaining, double decel, double cruise, double creep) const {
    const double v = std::sqrt(2.0 * kBrakeMargin * decel * std::max(0.0, remaining));
    return std::max(std::min(cruise, creep), std::min(cruise, v));
}

TrackSpeeds MotionController::fit(BodyVelocity body) const {
    TrackSpeeds t = kinematics_.tracksFor(body);
    const double m = std::max(std::abs(t.left_mm_s), std::abs(t.right_mm_s));
    if (m > limits_.max_track_speed_mm_s) {
        const double k = limits_.max_track_speed_mm_s / m;
        t.left_mm_s *= k;
        t.right_mm_s *= k;
    }
    return t;
}

Plan MotionController::plan(const DriveCommand& c, const MotionInputs& now) const {
    Plan p;
    const auto& par = kinematics_.parameters();
    const double maxSpeed = limits_.max_track_speed_mm_s;
    auto refuse = [&](const std::string& reason) {
        p.accepted = false;
        p.reason = reason;
        return p;
    };
    if (auto r = rangeProblem(c); !r.empty())
        return refuse(r);
    // Written to fail closed: a NaN never passes a check.
    auto checkTracks = [&](TrackSpeeds t) -> std::string {
        const double m = std::max(std::abs(t.left_mm_s), std::abs(t.right_mm_s));
        if (!std::isfinite(t.left_mm_s) || !std::isfinite(t.right_mm_s))
            return "the track speeds would not be finite numbers";
        if (!(m <= maxSpeed + 1e-9))
            return "the tracks would have to run at " + mm(m) + "/s, beyond the limit of " +
                   mm(maxSpeed) + "/s";
        if (!(m >= limits::kMinMotion_mm_s))
            return "the tracks would run at " + mm(m) + "/s, below the 1 mm/s at which " +
                   "the rover moves at all";
        return {};
    };
    auto checkOmega = [&](double omega) -> std::string {
        if (!(std::abs(omega) >= limits::kMinOmega_deg_s))
            return "angular speed " + std::to_string(omega) +
                   " deg/s is below 0.1 deg/s: " + "nothing would turn";
        return {};
    };
    auto checkRadius = [&](double radius) -> std::string {
        if (kinematics_.isStraight(radius))
            return "radius " + mm(radius) +
                   " is effectively infinite (its curvature is below the infinite turn radius "
                   "tolerance): use drive straight";
        if (std::abs(radius) < par.minimum_turn_radius_mm)
            return "radius " + mm(radius) + " is below the minimum turn radius of " +
                   mm(par.minimum_turn_radius_mm);
        return {};
    };

    switch (c.mode) {
        case DriveMode::Basic: {
            if (auto r = checkTracks({c.left_mm_s, c.right_mm_s}); !r.empty())
                return refuse(r);
            p.openEnded = true;
            break;
        }
        case DriveMode::Straight:
            if (auto r = checkTracks({c.speed_mm_s, c.speed_mm_s}); !r.empty())
                return refuse(r);
            p.openEnded = true;
            break;
        case DriveMode::StraightDistance:
            if (auto r = checkTracks({c.speed_mm_s, c.speed_mm_s}); !r.empty())
                return refuse(r);
            break;
        case DriveMode::Turn:
        case DriveMode::TurnAngle: {
            if (auto r = checkRadius(c.radius_mm); !r.empty())
                return refuse(r);
            if (auto r = checkOmega(c.omega_deg_s); !r.empty())
                return refuse(r);
            const TrackSpeeds t = kinematics_.tracksForTurn(c.radius_mm, degToRad(c.omega_deg_s));
            if (auto r = checkTracks(t); !r.empty())
                return refuse(r + "; lower the angular speed or the radius");
            p.openEnded = c.mode == DriveMode::Turn;
            break;
        }
        case DriveMode::ArcTo:
        case DriveMode::FacePoint: {
            if (!(c.speed_mm_s >= limits::kMinMotion_mm_s))
                return refuse("cruise speed must be at least 1 mm/s");
            if (!(c.speed_mm_s <= maxSpeed))
                return refuse("cruise speed " + mm(c.speed_mm_s) + "/s is beyond the limit of " +
                              mm(maxSpeed) + "/s");
            const Pose from = c.tail_first ? reversed(now.estimate) : now.estimate;
            double tx = 0, ty = 0;
            targetInRoverFrame(from, c.x_mm, c.y_mm, tx, ty);
            const double dist = std::hypot(tx, ty);
            if (dist <= limits_.arrival_tolerance_mm / 2)
                break;                                                    // already there
            const double arcRadius = dist * dist / (2.0 * std::abs(tx));  // inf when tx == 0
            if (c.mode == DriveMode::ArcTo) {
                if (ty < 0.0 && kinematics_.isStraight(arcRadius))
                    return refuse(
                        "the target is straight behind the rover: no arc tangent to the heading "
                        "reaches it; use face point (with --tail-first to back up to it)");
                if (!kinematics_.isStraight(arcRadius) && arcRadius < par.minimum_turn_radius_mm)
                    return refuse("the arc to the target has radius " + mm(arcRadius) +
                                  ", below the minimum turn radius of " +
                                  mm(par.minimum_turn_radius_mm) +
                                  ": unreachable along an arc; use face point");
            } else {
                if (!(c.omega_deg_s > 0.0))
                    return refuse("turn rate must be positive");
                if (auto r = checkOmega(c.omega_deg_s); !r.empty())
                    return refuse(r);
                const double radius = c.face_radius_mm.value_or(par.minimum_turn_radius_mm);
                if (radius < 0.0)
                    return refuse("face point radius must not be negative");
                if (radius < par.minimum_turn_radius_mm)
                    return refuse("radius " + mm(radius) + " is below the minimum turn radius of " +
                                  mm(par.minimum_turn_radius_mm));
                if (radius > 0.0) {
                    // Centre of the turn toward the target; the target inside that circle
                    // cannot be faced by turning on it.
                    const double side = tx < 0.0 ? -1.0 : 1.0;  // left: -1
                    const double cx = side * radius;            // rover frame
                    const double inside = std::hypot(tx - cx, ty);
                    if (inside < radius)
                        return refuse("the target is " + mm(inside) +
                                      " from the centre of the turn, inside its circle of radius " +
                                      mm(radius) + ": it cannot be faced with this radius (a " +
                                      "radius of at most " + mm(std::floor(arcRadius)) +
                                      " can, or use arc-to)");
                }
            }
            break;
        }
    }

    // The path: run a copy of this controller on ideal kinematics from the current pose.
    MotionController sim(*this);
    MotionInputs in = now;
    in.odometry = in.estimate;
    in.odometry_distance_mm = 0;
    in.odometry_turned_rad = 0;
    sim.start(c, in);
    p.path.push_back(in.estimate);
    double horizon = kPredictionLimit_s;
    if (c.mode == DriveMode::Basic || c.mode == DriveMode::Straight)
        horizon = 0;
    if (c.mode == DriveMode::Turn)
        horizon = std::min(kPredictionLimit_s, 2.0 * kPi / std::abs(degToRad(c.omega_deg_s)) + kDt);
    Pose last = in.estimate;
    bool finished = horizon == 0;
    for (double t = 0; t < horizon; t += kDt) {
        const Output out = sim.update(in);
        if (out.finished) {
            if (!out.succeeded)
                return refuse("planning: " + out.result);
            finished = true;
            break;
        }
        const BodyVelocity b = kinematics_.bodyFor(out.ground);
        in.estimate = integrateArc(in.estimate, b.forward_mm_s * kDt, b.omega_rad_s * kDt);
        if (!std::isfinite(in.estimate.x_mm) || !std::isfinite(in.estimate.y_mm) ||
            !std::isfinite(in.estimate.heading_rad))
            return refuse("planning: the predicted path is not finite");
        in.odometry = in.estimate;
        in.odometry_distance_mm += std::abs(b.forward_mm_s * kDt);
        in.odometry_turned_rad += b.omega_rad_s * kDt;
        if (std::hypot(in.estimate.x_mm - last.x_mm, in.estimate.y_mm - last.y_mm) > 20.0 ||
            std::abs(wrapAngle(in.estimate.heading_rad - last.heading_rad)) > degToRad(2.0)) {
            p.path.push_back(in.estimate);
            last = in.estimate;
        }
    }
    p.path.push_back(in.estimate);
    if (!finished && !p.openEnded)
        return refuse("the motion does not end within " + std::to_string(int(horizon)) +
                      " s in the planner's simulation");
    p.accepted = true;
    return p;
}

void MotionController::start(const DriveCommand& command, const MotionInputs& now) {
    command_ = command;
    startInputs_ = now;
    active_ = true;
    facing_ = command.mode != DriveMode::FacePoint;
    lastRemaining_ = std::numeric_limits<double>::infinity();
    closest_ = std::numeric_limits<double>::infinity();
}

MotionController::Output MotionController::arcStep(const Pose& estimate, double direction) {
    Output out;
    const auto& par = kinematics_.parameters();
    const Pose v = direction < 0 ? reversed(estimate) : estimate;
    double tx = 0, ty = 0;
    targetInRoverFrame(v, command_.x_mm, command_.y_mm, tx, ty);
    const double dist = std::hypot(tx, ty);
    closest_ = std::min(closest_, dist);
    if (dist <= limits_.arrival_tolerance_mm / 2) {
        out.finished = true;
        out.result = "reached the target, " + mm(std::round(dist)) + " away";
        return out;
    }
    double k = 2.0 * tx / (dist * dist);  // curvature, > 0 turns right
    const bool straight = std::abs(k) < par.infinite_radius_tolerance;
    const double sweep = 2.0 * std::atan2(std::abs(tx), ty);
    const double remaining = straight ? (ty > 0 ? dist : kPi * 1e6) : sweep / std::abs(k);
    if (remaining > lastRemaining_ + kPassedMargin_mm) {
        out.finished = true;
        out.succeeded = closest_ <= limits_.arrival_tolerance_mm;
        out.result = out.succeeded
                         ? "reached the target, " + mm(std::round(closest_)) + " away"
                         : "passed the target: closest approach " + mm(std::round(closest_)) +
                               ", beyond the arrival tolerance of " +
                               mm(limits_.arrival_tolerance_mm);
        return out;
    }
    lastRemaining_ = std::min(lastRemaining_, remaining);
    if (!straight && 1.0 / std::abs(k) < par.minimum_turn_radius_mm)
        k = (k > 0 ? 1.0 : -1.0) / par.minimum_turn_radius_mm;  // as tight as allowed
    const double decel = std::min(accel_.left_deceleration_mm_s2, accel_.right_deceleration_mm_s2);
    const double speed = brake(remaining, decel, command_.speed_mm_s, kCreep_mm_s);
    out.ground = fit({direction * speed, straight ? 0.0 : -speed * k});
    return out;
}

MotionController::Output MotionController::update(const MotionInputs& now) {
    Output out;
    if (!active_) {
        out.finished = true;
        return out;
    }
    const auto& par = kinematics_.parameters();
    const double decel = std::min(accel_.left_deceleration_mm_s2, accel_.right_deceleration_mm_s2);
    auto angularDecel = [&](double radius) {
        const double lever = std::max(std::abs(radius + par.cm_to_left_track_mm),
                                      std::abs(radius - par.cm_to_right_track_mm));
        return decel / std::max(lever, 1.0);
    };
    switch (command_.mode) {
        case DriveMode::Basic:
            out.ground = {command_.left_mm_s, command_.right_mm_s};
            break;
        case DriveMode::Straight:
            out.ground = {command_.speed_mm_s, command_.speed_mm_s};
            break;
        case DriveMode::StraightDistance: {
            const double done = now.odometry_distance_mm - startInputs_.odometry_distance_mm;
            const double remaining = std::abs(command_.distance_mm) - done;
            if (remaining <= 0.5) {
                out.finished = true;
                out.result = "drove " + mm(std::round(done)) + " (asked " +
                             mm(std::abs(command_.distance_mm)) + ")";
                break;
            }
            const double v = brake(remaining, decel, std::abs(command_.speed_mm_s), kCreep_mm_s);
            const double s = command_.speed_mm_s < 0 ? -v : v;
            out.ground = {s, s};
            break;
        }
        case DriveMode::Turn:
            out.ground =
                kinematics_.tracksForTurn(command_.radius_mm, degToRad(command_.omega_deg_s));
            break;
        case DriveMode::TurnAngle: {
            const double turned =
                std::abs(now.odometry_turned_rad - startInputs_.odometry_turned_rad);
            const double remaining = degToRad(std::abs(command_.angle_deg)) - turned;
            if (remaining <= std::max(degToRad(par.zero_angle_tolerance_deg), 1e-6)) {
                out.finished = true;
                std::ostringstream s;
                s.setf(std::ios::fixed);
                s.precision(2);
                s << "turned " << radToDeg(turned) << " deg (asked " << std::abs(command_.angle_deg)
                  << " deg)";
                out.result = s.str();
                break;
            }
            const double omega = std::abs(degToRad(command_.omega_deg_s));
            const double w =
                brake(remaining, angularDecel(command_.radius_mm), omega, kCreep_rad_s);
            out.ground =
                kinematics_.tracksForTurn(command_.radius_mm, command_.omega_deg_s < 0 ? -w : w);
            break;
        }
        case DriveMode::ArcTo:
            out = arcStep(now.estimate, 1.0);
            break;
        case DriveMode::FacePoint: {
            const double direction = command_.tail_first ? -1.0 : 1.0;
            if (!facing_) {
                const Pose v = command_.tail_first ? reversed(now.estimate) : now.estimate;
                const double dx = command_.x_mm - v.x_mm;
                const double dy = command_.y_mm - v.y_mm;
                if (std::hypot(dx, dy) <= limits_.arrival_tolerance_mm / 2) {
                    facing_ = true;
                } else {
                    const double bearing = wrapAngle(std::atan2(dy, dx) - v.heading_rad);
                    if (lastRemaining_ == std::numeric_limits<double>::infinity())
                        lastRemaining_ = bearing;  // remembers the turn's side
                    const bool overshot = (bearing > 0) != (lastRemaining_ > 0);
                    if (kinematics_.isZeroAngle(bearing) || overshot) {
                        facing_ = true;
                        lastRemaining_ = std::numeric_limits<double>::infinity();
                    } else {
                        const double radius =
                            command_.face_radius_mm.value_or(par.minimum_turn_radius_mm);
                        const double signedRadius = bearing > 0 ? -radius : radius;
                        const double w = brake(std::abs(bearing), angularDecel(signedRadius),
                                               degToRad(command_.omega_deg_s), kCreep_rad_s);
                        const double omega = bearing > 0 ? w : -w;
                        // Forward along the circle for the (possibly reversed) rover.
                        out.ground = fit({direction * w * radius, omega});
                        break;
                    }
                }
            }
            out = arcStep(now.estimate, direction);
            break;
        }
    }
    if (out.finished) {
        active_ = false;
        out.ground = {};
    }
    return out;
}

TrackSpeeds SpeedRamp::step(TrackSpeeds target, double dt_s) {
    // Never wedged: a target it cannot use is a stop, and the state stays finite.
    if (!std::isfinite(target.left_mm_s) || !std::isfinite(target.right_mm_s))
        target = {};
    if (!std::isfinite(current_.left_mm_s) || !std::isfinite(current_.right_mm_s))
        current_ = {};
    if (!std::isfinite(dt_s) || dt_s < 0.0)
        dt_s = 0.0;
    auto limit = [](double from, double to, double accel, double decel) {
        const bool slowing = std::abs(to) < std::abs(from) && (to * from >= 0.0);
        return slowing ? decel : accel;
    };
    const double dl = target.left_mm_s - current_.left_mm_s;
    const double dr = target.right_mm_s - current_.right_mm_s;
    const double tl =
        std::abs(dl) / limit(current_.left_mm_s, target.left_mm_s, accel_.left_acceleration_mm_s2,
                             accel_.left_deceleration_mm_s2);
    const double tr =
        std::abs(dr) / limit(current_.right_mm_s, target.right_mm_s,
                             accel_.right_acceleration_mm_s2, accel_.right_deceleration_mm_s2);
    const double t = std::max(tl, tr);
    if (t <= dt_s) {
        current_ = target;
    } else {
        current_.left_mm_s += dl * dt_s / t;
        current_.right_mm_s += dr * dt_s / t;
    }
    return current_;
}

double SpeedRamp::stoppingDistance(double speed_mm_s) const {
    const double decel = std::min(accel_.left_deceleration_mm_s2, accel_.right_deceleration_mm_s2);
    return speed_mm_s * speed_mm_s / (2.0 * decel);
}

}  // namespace rosa::mobility
