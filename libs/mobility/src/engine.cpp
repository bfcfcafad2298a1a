#include "rosa/mobility/engine.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rosa::mobility {
namespace {

std::string mm(double v) {
    return std::to_string(static_cast<long long>(std::lround(v))) + " mm";
}

long long millis(Duration d) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(d).count();
}

MotionLimits cappedLimits(const EngineConfig& c, const TrackDrive& drive) {
    MotionLimits l = c.limits;
    const double grip = 1.0 - std::max(c.parameters.left_slip, c.parameters.right_slip);
    l.max_track_speed_mm_s =
        std::min(l.max_track_speed_mm_s, drive.info().max_belt_speed_mm_s * grip);
    return l;
}

// Where the rover would come to rest if it started braking at the next tick, with a little
// margin: the stopping distance plus 60 ms of travel.
double brakingMargin(const SpeedRamp& ramp, double v) {
    return ramp.stoppingDistance(v) + std::abs(v) * 0.06 + 2.0;
}

}  // namespace

const char* toString(StopCause cause) {
    switch (cause) {
        case StopCause::Operator:
            return "operator";
        case StopCause::Watchdog:
            return "watchdog";
        case StopCause::LinkLost:
            return "link lost";
        case StopCause::Geofence:
            return "geofence";
        case StopCause::Fault:
            return "fault";
        case StopCause::Shutdown:
            return "shutdown";
    }
    return "unknown";
}

MobilityEngine::MobilityEngine(TrackDrive& drive, Clock& clock, EngineConfig config)
    : drive_(drive),
      clock_(clock),
      config_(config),
      odometry_(config.parameters, drive.info().counts_per_mm, config.start),
      controller_(config.parameters, config.accelerations, cappedLimits(config, drive)),
      ramp_(config.accelerations),
      average_(config.parameters.speed_samples),
      estimate_(config.start),
      lastOdometry_(config.start),
      lastTick_(clock.now()),
      lastKeepAlive_(clock.now()) {
    config_.parameters.validate();
    config_.accelerations.validate();
    if (!(config_.geofence.reach_mm > 0.0))
        throw InvalidParameter("the geofence reach must be positive");
    odometry_.update(drive_.readEncoders());
    drive_.stop();
}

MobilityEngine::Result MobilityEngine::activate() {
    if (state_ == State::Fault) {
        const std::string f = drive_.fault();
        if (!f.empty())
            return {false, "the track drives still report a fault: " + f};
        fault_.clear();
    }
    if (state_ == State::Inactive || state_ == State::Fault)
        state_ = State::Idle;
    return {};
}

MotionInputs MobilityEngine::inputs() const {
    MotionInputs in;
    in.odometry = odometry_.pose();
    in.odometry_distance_mm = odometry_.distance_mm();
    in.odometry_turned_rad = odometry_.turned_rad();
    in.estimate = estimate_;
    return in;
}

double MobilityEngine::distanceFromLander(const Pose& p) const {
    return std::hypot(p.x_mm - config_.geofence.centre_x_mm, p.y_mm - config_.geofence.centre_y_mm);
}

std::string MobilityEngine::geofenceViolation(const std::vector<Pose>& path) const {
    const double reach = config_.geofence.reach_mm;
    const double from = distanceFromLander(estimate_);
    double worst = 0.0;
    for (const Pose& p : path) {
        const double d = distanceFromLander(p);
        // Beyond the reach, and not on the way back in.
        if (d > reach && d > from + 1.0)
            worst = std::max(worst, d);
    }
    if (worst == 0.0)
        return {};
    return "geofence: the motion would take the rover " + mm(worst) +
           " from the lander, beyond the tether reach of " + mm(reach);
}

MobilityEngine::Result MobilityEngine::drive(const DriveCommand& command,
                                             std::uint64_t command_id) {
    if (state_ == State::Inactive)
        return {false, "the rover is not started: send start first"};
    if (state_ == State::Fault)
        return {false, "the rover is stopped by a fault (" + fault_ + "): send start to clear it"};
    if (linkLost_)
        return {false, "the hub link is down"};
    const Plan plan = controller_.plan(command, inputs());
    if (!plan.accepted)
        return {false, plan.reason};
    if (auto r = geofenceViolation(plan.path); !r.empty())
        return {false, r};
    if (command.mode == DriveMode::Basic || command.mode == DriveMode::Straight) {
        // Modes 1 and 2: refuse heading out when already at the fence.
        const Kinematics k(config_.parameters);
        const TrackSpeeds t = command.mode == DriveMode::Basic
                                  ? TrackSpeeds{command.left_mm_s, command.right_mm_s}
                                  : TrackSpeeds{command.speed_mm_s, command.speed_mm_s};
        const double v = k.bodyFor(t).forward_mm_s;
        const double rx = estimate_.x_mm - config_.geofence.centre_x_mm;
        const double ry = estimate_.y_mm - config_.geofence.centre_y_mm;
        const double outward =
            v * (std::cos(estimate_.heading_rad) * rx + std::sin(estimate_.heading_rad) * ry);
        if (outward > 0.0 &&
            distanceFromLander(estimate_) + brakingMargin(ramp_, v) >= config_.geofence.reach_mm)
            return {false, "geofence: the rover is " + mm(distanceFromLander(estimate_)) +
                               " from the lander, at the tether reach of " +
                               mm(config_.geofence.reach_mm) + ", and this motion heads outward"};
    }
    if (controller_.active())
        endCommand(false, "replaced by command " + std::to_string(command_id));
    controller_.start(command, inputs());
    commandId_ = command_id;
    state_ = State::Moving;
    lastStopReason_.clear();
    return {};
}

void MobilityEngine::endCommand(bool succeeded, const std::string& reason) {
    if (commandId_)
        events_.push_back({*commandId_, succeeded, reason});
    commandId_.reset();
    controller_.cancel();
}

void MobilityEngine::stop(StopCause cause, const std::string& reason) {
    std::string text = reason;
    if (text.empty())
        text = std::string("stopped: ") + toString(cause);
    const bool wasMoving = moving();
    if (controller_.active() || commandId_)
        endCommand(false, text);
    if (wasMoving || cause == StopCause::Fault)
        lastStopReason_ = text;
    switch (cause) {
        case StopCause::Fault:
            fault_ = reason;
            state_ = State::Fault;
            ramp_.reset();
            drive_.stop();
            break;
        case StopCause::Shutdown:
            state_ = State::Inactive;
            ramp_.reset();
            drive_.stop();
            break;
        default:
            if (wasMoving)
                state_ = State::Stopping;
            // The first step of the ramp down goes out now, not at the next tick.
            drive_.setBeltSpeeds(Kinematics(config_.parameters).beltForGround(ramp_.current()));
            break;
    }
}

MobilityEngine::Result MobilityEngine::setParameters(const MobilityParameters& parameters) {
    if (moving())
        return {false, "parameters can only be changed while the rover is idle (it is " +
                           status().state + ")"};
    try {
        parameters.validate();
        config_.parameters = parameters;
        odometry_.setParameters(parameters);
        controller_ =
            MotionController(parameters, config_.accelerations, cappedLimits(config_, drive_));
        average_.setSamples(parameters.speed_samples);
    } catch (const std::exception& e) {
        return {false, e.what()};
    }
    return {};
}

MobilityEngine::Result MobilityEngine::setAccelerations(const AccelerationSettings& accelerations) {
    if (moving())
        return {false, "accelerations can only be changed while the rover is idle (it is " +
                           status().state + ")"};
    try {
        accelerations.validate();
        config_.accelerations = accelerations;
        controller_ =
            MotionController(config_.parameters, accelerations, cappedLimits(config_, drive_));
        ramp_.setAccelerations(accelerations);
    } catch (const std::exception& e) {
        return {false, e.what()};
    }
    return {};
}

MobilityEngine::Result MobilityEngine::setPose(const Pose& pose) {
    if (moving())
        return {false, "the pose can only be set while the rover is idle"};
    if (!std::isfinite(pose.x_mm) || !std::isfinite(pose.y_mm) || !std::isfinite(pose.heading_rad))
        return {false, "the pose must be finite numbers"};
    odometry_.reset(pose);
    estimate_ = pose;
    lastOdometry_ = pose;
    fromLocalization_ = false;
    return {};
}

void MobilityEngine::positionFix(const Pose& pose, TimePoint measured) {
    if (clock_.now() - measured > config_.fix_max_age)
        return;
    if (!std::isfinite(pose.x_mm) || !std::isfinite(pose.y_mm) || !std::isfinite(pose.heading_rad))
        return;
    estimate_ = pose;
    estimate_.heading_rad = wrapAngle(pose.heading_rad);
    fromLocalization_ = true;
}

void MobilityEngine::keepAlive() {
    lastKeepAlive_ = clock_.now();
}

void MobilityEngine::linkChanged(bool lost) {
    linkLost_ = lost;
    if (lost && moving())
        stop(StopCause::LinkLost, "stopped: the hub link was lost");
    if (!lost)
        lastKeepAlive_ = clock_.now();
}

std::vector<MotionEvent> MobilityEngine::tick() {
    const TimePoint now = clock_.now();
    const double dt = std::max(0.0, toSeconds(now - lastTick_));
    lastTick_ = now;

    odometry_.update(drive_.readEncoders());
    // The estimate moves by the odometry's motion, taken in the rover's own frame.
    const Pose o = odometry_.pose();
    const double dx = o.x_mm - lastOdometry_.x_mm;
    const double dy = o.y_mm - lastOdometry_.y_mm;
    const double fwd =
        dx * std::cos(lastOdometry_.heading_rad) + dy * std::sin(lastOdometry_.heading_rad);
    const double left =
        -dx * std::sin(lastOdometry_.heading_rad) + dy * std::cos(lastOdometry_.heading_rad);
    const double dh = wrapAngle(o.heading_rad - lastOdometry_.heading_rad);
    estimate_.x_mm +=
        fwd * std::cos(estimate_.heading_rad) - left * std::sin(estimate_.heading_rad);
    estimate_.y_mm +=
        fwd * std::sin(estimate_.heading_rad) + left * std::cos(estimate_.heading_rad);
    estimate_.heading_rad = wrapAngle(estimate_.heading_rad + dh);
    lastOdometry_ = o;
    average_.add(odometry_.speed_mm_s());

    if (const std::string f = drive_.fault(); !f.empty() && state_ != State::Fault)
        stop(StopCause::Fault, "stopped: track drive fault: " + f);
    if (state_ == State::Moving && config_.watchdog_timeout > Duration::zero() &&
        now - lastKeepAlive_ > config_.watchdog_timeout)
        stop(StopCause::Watchdog, "stopped by the watchdog: no keep-alive from the ground for " +
                                      std::to_string(millis(now - lastKeepAlive_)) + " ms (limit " +
                                      std::to_string(millis(config_.watchdog_timeout)) + " ms)");

    TrackSpeeds target{};
    if (state_ == State::Moving) {
        const auto out = controller_.update(inputs());
        if (out.finished) {
            endCommand(out.succeeded, out.result);
            state_ = State::Stopping;
        } else {
            target = out.ground;
        }
    }
    if (state_ == State::Moving) {
        // Stop before the tether's reach: where the rover would come to rest if it braked now.
        const Kinematics k(config_.parameters);
        const double v = k.bodyFor(ramp_.current()).forward_mm_s;
        const double brake = brakingMargin(ramp_, v) * (v < 0 ? -1.0 : 1.0);
        const double rx = estimate_.x_mm - config_.geofence.centre_x_mm;
        const double ry = estimate_.y_mm - config_.geofence.centre_y_mm;
        const double px = rx + brake * std::cos(estimate_.heading_rad);
        const double py = ry + brake * std::sin(estimate_.heading_rad);
        const double outward =
            v * (std::cos(estimate_.heading_rad) * rx + std::sin(estimate_.heading_rad) * ry);
        if (outward > 0.0 && std::hypot(px, py) >= config_.geofence.reach_mm) {
            stop(StopCause::Geofence, "stopped by the geofence: the rover is " +
                                          mm(std::hypot(rx, ry)) +
                                          " from the lander and would pass the tether reach of " +
                                          mm(config_.geofence.reach_mm));
            target = {};
        }
    }
    const TrackSpeeds ground = ramp_.step(target, dt);
    if (state_ == State::Stopping && ground.left_mm_s == 0.0 && ground.right_mm_s == 0.0) {
        const TrackSpeeds measured = odometry_.trackSpeeds();
        if (std::abs(measured.left_mm_s) < 1.0 && std::abs(measured.right_mm_s) < 1.0)
            state_ = State::Idle;
    }
    if (state_ == State::Fault || state_ == State::Inactive)
        drive_.stop();
    else
        drive_.setBeltSpeeds(Kinematics(config_.parameters).beltForGround(ground));

    std::vector<MotionEvent> events;
    events.swap(events_);
    return events;
}

EngineStatus MobilityEngine::status() const {
    EngineStatus s;
    s.pose = estimate_;
    s.track_speeds = odometry_.trackSpeeds();
    s.speed_mm_s = odometry_.speed_mm_s();
    s.average_speed_mm_s = average_.value();
    switch (state_) {
        case State::Inactive:
            s.state = "inactive";
            break;
        case State::Idle:
            s.state = "idle";
            break;
        case State::Moving:
            s.state = "moving";
            break;
        case State::Stopping:
            s.state = "stopping";
            break;
        case State::Fault:
            s.state = "fault";
            break;
    }
    if (controller_.active()) {
        s.mode = controller_.command().mode;
        const auto m = controller_.command().mode;
        if (m == DriveMode::ArcTo || m == DriveMode::FacePoint)
            s.target = std::make_pair(controller_.command().x_mm, controller_.command().y_mm);
    }
    s.command_id = commandId_;
    s.position_source = fromLocalization_ ? "localization" : "odometry";
    s.distance_from_lander_mm = distanceFromLander(estimate_);
    s.last_stop_reason = lastStopReason_;
    s.fault = fault_;
    return s;
}

}  // namespace rosa::mobility
