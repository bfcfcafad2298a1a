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

bool finite(const Pose& p) {
    return std::isfinite(p.x_mm) && std::isfinite(p.y_mm) && std::isfinite(p.heading_rad);
}

void require(const std::string& problem) {
    if (!problem.empty())
        throw InvalidParameter(problem);
}

// A track whose encoder says it moved more than twice the motors' top speed (plus 20 mm)
// since the last reading did not: the reading is wrong.
constexpr double kEncoderJumpSlack_mm = 20.0;
// Stopping with the ramp at zero and the tracks still turning this long: a fault.
constexpr Duration kStopStall = std::chrono::seconds(5);

}  // namespace

void validate(const EngineConfig& c) {
    using namespace limits;
    c.parameters.validate();
    c.accelerations.validate();
    require(poseProblem(c.start.x_mm, c.start.y_mm, c.start.heading_rad));
    require(outOfRange("geofence centre_x_mm", c.geofence.centre_x_mm, kMaxCoordinate_mm, "mm"));
    require(outOfRange("geofence centre_y_mm", c.geofence.centre_y_mm, kMaxCoordinate_mm, "mm"));
    if (!(c.geofence.reach_mm > 0.0 && c.geofence.reach_mm <= kMaxCoordinate_mm))
        throw InvalidParameter("the geofence reach must be in (0, 100000] mm");
    if (!(c.limits.max_track_speed_mm_s > 0.0 &&
          c.limits.max_track_speed_mm_s <= kMaxTrackSpeedLimit_mm_s))
        throw InvalidParameter("max_track_speed_mm_s must be in (0, 10000] mm/s");
    if (!(c.limits.arrival_tolerance_mm >= kMinArrivalTolerance_mm &&
          c.limits.arrival_tolerance_mm <= kMaxArrivalTolerance_mm))
        throw InvalidParameter("arrival_tolerance_mm must be in [1, 1000] mm");
    if (c.watchdog_timeout && *c.watchdog_timeout <= Duration::zero())
        throw InvalidParameter("the watchdog time-out must be positive (off is nullopt)");
    if (c.fix_max_age < Duration::zero())
        throw InvalidParameter("the fix age must not be negative");
    const FixGate& g = c.fix_gate;
    if (!(g.sigmas >= 1.0 && g.sigmas <= 10.0))
        throw InvalidParameter("fix_gate sigmas must be in [1, 10]");
    if (!(g.sigma_mm >= 1.0 && g.sigma_mm <= 1000.0))
        throw InvalidParameter("fix_gate sigma_mm must be in [1, 1000] mm");
    if (!(g.sigma_fraction >= 0.0 && g.sigma_fraction <= 0.1))
        throw InvalidParameter("fix_gate sigma_fraction must be in [0, 0.1]");
    if (!(g.drift_fraction >= 0.0 && g.drift_fraction <= 1.0))
        throw InvalidParameter("fix_gate drift_fraction must be in [0, 1]");
    if (!(g.heading_sigma_deg >= 0.1 && g.heading_sigma_deg <= 60.0))
        throw InvalidParameter("fix_gate heading_sigma_deg must be in [0.1, 60] deg");
    if (!(g.heading_drift_deg_per_m >= 0.0 && g.heading_drift_deg_per_m <= 180.0))
        throw InvalidParameter("fix_gate heading_drift_deg_per_m must be in [0, 180] deg/m");
}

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

Engine::Engine(TrackDrive& drive, Clock& clock, EngineConfig config)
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
    validate(config_);
    lastReading_ = drive_.readEncoders();
    odometry_.update(*lastReading_);
    drive_.stop();
}

Engine::Result Engine::activate() {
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

MotionInputs Engine::inputs() const {
    MotionInputs in;
    in.odometry = odometry_.pose();
    in.odometry_distance_mm = odometry_.distance_mm();
    in.odometry_turned_rad = odometry_.turned_rad();
    in.estimate = estimate_;
    return in;
}

double Engine::distanceFromLander(const Pose& p) const {
    return std::hypot(p.x_mm - config_.geofence.centre_x_mm, p.y_mm - config_.geofence.centre_y_mm);
}

std::string Engine::geofenceViolation(const std::vector<Pose>& path) const {
    const double reach = config_.geofence.reach_mm;
    const double from = distanceFromLander(estimate_);
    if (!std::isfinite(from))
        return "geofence: the pose estimate is not a finite number";
    // Each point with the estimate's uncertainty, grown by the drift bound over the path to
    // it: where the rover may really be (FixGate).
    double margin = uncertainty_mm();
    double worst = 0.0, worstMargin = 0.0;
    Pose last = estimate_;
    for (const Pose& p : path) {
        const double d = distanceFromLander(p);
        if (!std::isfinite(d))
            return "geofence: the predicted path is not finite";
        margin +=
            config_.fix_gate.drift_fraction * std::hypot(p.x_mm - last.x_mm, p.y_mm - last.y_mm);
        last = p;
        // Beyond the reach, and not on the way back in (fails closed: NaN is a violation).
        if (!(d + margin <= reach || d <= from + 1.0)) {
            if (d >= worst)
                worstMargin = margin;
            worst = std::max(worst, d);
        }
    }
    if (worst == 0.0)
        return {};
    return "geofence: the motion would take the rover " + mm(worst) + " (+- " + mm(worstMargin) +
           ", the pose's uncertainty with " + mm(drivenSinceFix()) +
           " driven since the last accepted fix) from the lander, beyond the tether reach of " +
           mm(reach);
}

Engine::Result Engine::drive(const DriveCommand& command, std::uint64_t command_id) {
    if (state_ == State::Inactive)
        return {false, "the rover is not started: send start first"};
    if (state_ == State::Fault)
        return {false, "the rover is stopped by a fault (" + fault_ + "): send start to clear it"};
    if (linkLost_)
        return {false, "the hub link is down"};
    if (auto r = rangeProblem(command); !r.empty())
        return {false, r};
    if (!finite(estimate_))
        return {false, "the pose estimate is not a finite number: set the pose first"};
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
        const bool inward = outward <= 0.0;
        const bool inside =
            distanceFromLander(estimate_) + uncertainty_mm() + brakingMargin(ramp_, v) <
            config_.geofence.reach_mm;
        if (!(inward || inside))  // NaN fails closed
            return {false, "geofence: the rover is " + mm(distanceFromLander(estimate_)) + " (+- " +
                               mm(uncertainty_mm()) + ") from the lander, at the tether reach of " +
                               mm(config_.geofence.reach_mm) + ", and this motion heads outward"};
    }
    if (controller_.active())
        endCommand(false, "replaced by command " + std::to_string(command_id));
    controller_.start(command, inputs());
    commandId_ = command_id;
    state_ = State::Moving;
    lastKeepAlive_ = clock_.now();  // the watchdog's window starts with the command
    lastStopReason_.clear();
    return {};
}

void Engine::endCommand(bool succeeded, const std::string& reason) {
    if (commandId_)
        events_.push_back({*commandId_, succeeded, reason});
    commandId_.reset();
    controller_.cancel();
}

void Engine::stop(StopCause cause, const std::string& reason) {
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

Engine::Result Engine::setParameters(const MobilityParameters& parameters) {
    if (moving())
        return {false, "parameters can only be changed while the rover is idle (it is " +
                           std::string(toString(state_)) + ")"};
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

Engine::Result Engine::setAccelerations(const AccelerationSettings& accelerations) {
    if (moving())
        return {false, "accelerations can only be changed while the rover is idle (it is " +
                           std::string(toString(state_)) + ")"};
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

Engine::Result Engine::setPose(const Pose& pose) {
    if (moving())
        return {false, "the pose can only be set while the rover is idle"};
    if (auto r = limits::poseProblem(pose.x_mm, pose.y_mm, pose.heading_rad); !r.empty())
        return {false, r};
    odometry_.reset(pose);
    estimate_ = pose;
    lastOdometry_ = pose;
    fromLocalization_ = false;
    // The operator's pose is the new reference: exact, nothing driven since.
    anchorSigma_mm_ = 0.0;
    anchorTravel_mm_ = travel_mm_;
    history_.clear();
    return {};
}

Engine::Result Engine::positionFix(double x_mm, double y_mm, std::optional<double> heading_rad,
                                   TimePoint measured) {
    if (auto r = limits::poseProblem(x_mm, y_mm, heading_rad); !r.empty())
        return {false, r};
    if (clock_.now() - measured > config_.fix_max_age)
        return {false, "the fix is " + std::to_string(millis(clock_.now() - measured)) +
                           " ms old (limit " + std::to_string(millis(config_.fix_max_age)) +
                           " ms)"};
    // Where the estimate was when the fix was measured: the motion since then, in the
    // rover's frame at that time, is added to the fix.
    Pose then = estimate_;
    double travelThen = travel_mm_;
    for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
        if (it->time <= measured) {
            then = it->estimate;
            travelThen = it->travel_mm;
            break;
        }
    }
    const double dx = estimate_.x_mm - then.x_mm, dy = estimate_.y_mm - then.y_mm;
    const double fwd = dx * std::cos(then.heading_rad) + dy * std::sin(then.heading_rad);
    const double left = -dx * std::sin(then.heading_rad) + dy * std::cos(then.heading_rad);
    const double turned = wrapAngle(estimate_.heading_rad - then.heading_rad);
    const double fixHeading = heading_rad ? wrapAngle(*heading_rad) : then.heading_rad;
    Pose fixed;
    fixed.x_mm = x_mm + fwd * std::cos(fixHeading) - left * std::sin(fixHeading);
    fixed.y_mm = y_mm + fwd * std::sin(fixHeading) + left * std::cos(fixHeading);
    fixed.heading_rad = wrapAngle(fixHeading + turned);
    if (!finite(fixed))
        return {false, "the fix carried forward is not a finite pose"};
    // The jump gate (FixGate): the fix against the estimate, within its own uncertainty,
    // the last fix's and the odometry's drift since.
    const FixGate& g = config_.fix_gate;
    const double sigma = g.sigma_mm + g.sigma_fraction * std::hypot(x_mm, y_mm);
    const double driven = drivenSinceFix();
    const double allowed = g.sigmas * (sigma + anchorSigma_mm_) + g.drift_fraction * driven;
    const double jump = std::hypot(fixed.x_mm - estimate_.x_mm, fixed.y_mm - estimate_.y_mm);
    const double allowedTurn =
        degToRad(g.sigmas * g.heading_sigma_deg + g.heading_drift_deg_per_m * driven / 1000.0);
    const double turn =
        heading_rad ? std::abs(wrapAngle(fixed.heading_rad - estimate_.heading_rad)) : 0.0;
    if (!relocalize_) {
        std::ostringstream why;
        if (!(jump <= allowed)) {
            why << "the fix jumps " << mm(jump) << " from the odometry's estimate, more than the "
                << mm(allowed) << " its uncertainty allows (" << g.sigmas << " x (" << mm(sigma)
                << " + " << mm(anchorSigma_mm_) << " of the last fix) + " << g.drift_fraction
                << " x " << mm(driven) << " driven since)";
        } else if (!(turn <= allowedTurn)) {
            why << "the fix turns the heading by " << std::lround(radToDeg(turn))
                << " deg, more than the " << std::lround(radToDeg(allowedTurn))
                << " deg its uncertainty and " << mm(driven) << " driven since allow";
        }
        if (!why.str().empty())
            return {false, why.str() + "; send relocalize to take the next fix as it is"};
    }
    relocalize_ = false;
    anchorSigma_mm_ = sigma;
    anchorTravel_mm_ = std::min(travelThen, travel_mm_);
    estimate_.x_mm = fixed.x_mm;
    estimate_.y_mm = fixed.y_mm;
    if (heading_rad)
        estimate_.heading_rad = fixed.heading_rad;
    history_.clear();  // the old estimates no longer describe this one's past
    fromLocalization_ = true;
    return {};
}

Engine::Result Engine::positionFix(const Pose& pose, TimePoint measured) {
    return positionFix(pose.x_mm, pose.y_mm, pose.heading_rad, measured);
}

void Engine::relocalize() {
    relocalize_ = true;
}

double Engine::uncertainty_mm() const {
    return config_.fix_gate.sigmas * anchorSigma_mm_ +
           config_.fix_gate.drift_fraction * drivenSinceFix();
}

bool Engine::readEncoders() {
    const EncoderReading reading = drive_.readEncoders();
    const EncoderReading last = lastReading_.value_or(reading);
    lastReading_ = reading;
    const TrackDriveInfo info = drive_.info();
    const double dt = std::max(0.0, toSeconds(reading.time - last.time));
    const double possible_mm = 2.0 * info.max_belt_speed_mm_s * dt + kEncoderJumpSlack_mm;
    const double left_mm =
        std::abs(static_cast<double>(reading.left_counts - last.left_counts)) / info.counts_per_mm;
    const double right_mm =
        std::abs(static_cast<double>(reading.right_counts - last.right_counts)) /
        info.counts_per_mm;
    if (left_mm <= possible_mm && right_mm <= possible_mm) {
        odometry_.update(reading);
        travel_mm_ += (left_mm + right_mm) / 2.0;
        return true;
    }
    odometry_.rebase(reading);  // not integrated: a recovered drive starts from here
    stop(StopCause::Fault, "stopped: the track encoders jumped " + mm(std::max(left_mm, right_mm)) +
                               " in " + std::to_string(millis(reading.time - last.time)) +
                               " ms, more than the motors can move (" + mm(possible_mm) + ")");
    return false;
}

void Engine::keepAlive() {
    lastKeepAlive_ = clock_.now();
}

void Engine::linkChanged(bool lost) {
    linkLost_ = lost;
    if (lost && moving())
        stop(StopCause::LinkLost, "stopped: the hub link was lost");
    if (!lost)
        lastKeepAlive_ = clock_.now();
}

std::vector<MotionEvent> Engine::tick() {
    const TimePoint now = clock_.now();
    const double dt = std::max(0.0, toSeconds(now - lastTick_));
    lastTick_ = now;

    readEncoders();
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
    history_.push_back({now, estimate_, travel_mm_});
    while (!history_.empty() && now - history_.front().time > config_.fix_max_age)
        history_.pop_front();
    average_.add(odometry_.speed_mm_s());
    if (!finite(estimate_)) {
        // Cannot happen with inputs in range; if it does, fall back to odometry and stop.
        estimate_ = o;
        fromLocalization_ = false;
        if (moving())
            stop(StopCause::Geofence, "stopped: the pose estimate was not a finite number");
    }

    if (const std::string f = drive_.fault(); !f.empty() && state_ != State::Fault)
        stop(StopCause::Fault, "stopped: track drive fault: " + f);
    if (state_ == State::Moving && config_.watchdog_timeout &&
        now - lastKeepAlive_ > *config_.watchdog_timeout)
        stop(StopCause::Watchdog, "stopped by the watchdog: no keep-alive from the ground for " +
                                      std::to_string(millis(now - lastKeepAlive_)) + " ms (limit " +
                                      std::to_string(millis(*config_.watchdog_timeout)) + " ms)");

    TrackSpeeds target{};
    if (state_ == State::Moving) {
        const auto out = controller_.update(inputs());
        if (out.finished) {
            endCommand(out.succeeded, out.result);
            state_ = State::Stopping;
        } else if (!std::isfinite(out.ground.left_mm_s) || !std::isfinite(out.ground.right_mm_s)) {
            stop(StopCause::Operator, "stopped: the drive mode asked for a non-finite speed");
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
        const bool inward = outward <= 0.0;
        const double u = uncertainty_mm();
        const bool inside = std::hypot(px, py) + u < config_.geofence.reach_mm;
        if (!(inward || inside)) {  // NaN fails closed
            stop(StopCause::Geofence,
                 "stopped by the geofence: the rover is " + mm(std::hypot(rx, ry)) + " (+- " +
                     mm(u) + ", " + mm(drivenSinceFix()) +
                     " driven since the last accepted fix) from the lander and would pass the "
                     "tether reach of " +
                     mm(config_.geofence.reach_mm));
            target = {};
        }
    }
    const TrackSpeeds ground = ramp_.step(target, dt);
    if (state_ == State::Stopping && ground.left_mm_s == 0.0 && ground.right_mm_s == 0.0) {
        const TrackSpeeds measured = odometry_.trackSpeeds();
        if (!stoppedRampSince_)
            stoppedRampSince_ = now;
        if (std::abs(measured.left_mm_s) < 1.0 && std::abs(measured.right_mm_s) < 1.0) {
            state_ = State::Idle;
        } else if (now - *stoppedRampSince_ > kStopStall) {
            // Never "stopping" for good: tracks that do not stop when told are a fault.
            stop(StopCause::Fault, "stopped: the tracks still move " +
                                       std::to_string(millis(now - *stoppedRampSince_)) +
                                       " ms after they were commanded to stop");
        }
    }
    if (state_ != State::Stopping)
        stoppedRampSince_.reset();
    if (state_ == State::Fault || state_ == State::Inactive)
        drive_.stop();
    else
        drive_.setBeltSpeeds(Kinematics(config_.parameters).beltForGround(ground));

    std::vector<MotionEvent> events;
    events.swap(events_);
    return events;
}

const char* toString(Engine::State state) {
    switch (state) {
        case Engine::State::Inactive:
            return "inactive";
        case Engine::State::Idle:
            return "idle";
        case Engine::State::Moving:
            return "moving";
        case Engine::State::Stopping:
            return "stopping";
        case Engine::State::Fault:
            return "fault";
    }
    return "unknown";
}

EngineStatus Engine::status() const {
    EngineStatus s;
    s.pose = estimate_;
    s.track_speeds = odometry_.trackSpeeds();
    s.speed_mm_s = odometry_.speed_mm_s();
    s.average_speed_mm_s = average_.value();
    s.state = state_;
    if (controller_.active()) {
        s.mode = controller_.command().mode;
        const auto m = controller_.command().mode;
        if (m == DriveMode::ArcTo || m == DriveMode::FacePoint)
            s.target = std::make_pair(controller_.command().x_mm, controller_.command().y_mm);
    }
    s.command_id = commandId_;
    s.position_source = fromLocalization_ ? "localization" : "odometry";
    s.position_uncertainty_mm = uncertainty_mm();
    s.driven_since_fix_mm = drivenSinceFix();
    s.relocalize_armed = relocalize_;
    s.distance_from_lander_mm = distanceFromLander(estimate_);
    s.last_stop_reason = lastStopReason_;
    s.fault = fault_;
    return s;
}

}  // namespace rosa::mobility
