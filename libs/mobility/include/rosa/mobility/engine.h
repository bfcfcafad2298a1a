#pragma once
// The rover's mobility, without any messaging: track drives, odometry, the pose estimate
// (localization fixes + odometry), the drive modes, the acceleration ramp, and the safety
// rules (watchdog, geofence, stop). The rosad mobility module wraps it in hub messages;
// tests drive it directly on a ManualClock.
//
// States (Engine::State): Inactive until activate() (thesis Figure 21: start), then Idle,
// Moving, Stopping (ramping down to rest), and back to Idle. A track-drive fault stops the
// rover and leaves it in Fault until activate() is called again. On the wire the state is
// its name (toString(Engine::State): "inactive", "idle", ...).

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "rosa/mobility/drive_modes.h"
#include "rosa/mobility/odometry.h"
#include "rosa/mobility/track_drive.h"

namespace rosa::mobility {

// How far a localization fix may move the estimate (docs/mobility.md, "Which fixes are
// taken"). A fix's own uncertainty is sigma_mm + sigma_fraction x its range from the lander
// (the stereo's error grows with range: half a percent at 13 m, thesis Table 5). A fix is
// taken when it lies within
//   sigmas x (its sigma + the sigma of the last accepted fix) + drift_fraction x driven
// of the estimate, `driven` being the track travel since the last accepted fix (the
// odometry's drift bound), and its heading within
//   sigmas x heading_sigma_deg + heading_drift_deg_per_m x driven.
// Otherwise it is refused with the numbers, unless the operator armed relocalize(). The
// geofence keeps the same bound as a margin: the estimate's uncertainty is
//   sigmas x (sigma of the last accepted fix) + drift_fraction x driven.
struct FixGate {
    double sigmas = 3.0;
    double sigma_mm = 20.0;
    double sigma_fraction = 0.005;
    double drift_fraction = 0.1;
    double heading_sigma_deg = 5.0;
    double heading_drift_deg_per_m = 10.0;
};

struct EngineConfig {
    MobilityParameters parameters;
    AccelerationSettings accelerations;
    MotionLimits limits;  // max_track_speed_mm_s is capped by the drive's belt limit
    Pose start;           // the rover's pose when the daemon starts, in the site frame
    Geofence geofence;
    // The ground link's keep-alive must arrive this often while moving; nullopt is "off"
    // (the configuration's word "off": no number turns it off).
    std::optional<Duration> watchdog_timeout = std::chrono::milliseconds(1000);
    // A localization fix older than this when it arrives is ignored.
    Duration fix_max_age = std::chrono::milliseconds(2000);
    FixGate fix_gate;
};

enum class StopCause { Operator, Watchdog, LinkLost, Geofence, Fault, Shutdown };
const char* toString(StopCause cause);

struct EngineStatus;

// What happened to a command: finished (done) or ended early (stopped).
struct MotionEvent {
    std::uint64_t command_id = 0;
    bool succeeded = false;
    std::string reason;
};

class Engine {
  public:
    enum class State { Inactive, Idle, Moving, Stopping, Fault };

    Engine(TrackDrive& drive, Clock& clock, EngineConfig config);

    struct Result {
        bool ok = true;
        std::string reason;  // why it was refused
    };

    Result activate();
    // Plans, checks against the geofence and the state, and starts (the watchdog's window
    // starts with it). The reason says why not.
    Result drive(const DriveCommand& command, std::uint64_t command_id);
    // Always works: ramps the tracks down at the deceleration limits (Shutdown and Fault
    // command zero at once). The running command ends with `reason`.
    void stop(StopCause cause, const std::string& reason = {});
    Result setParameters(const MobilityParameters& parameters);
    Result setAccelerations(const AccelerationSettings& accelerations);
    Result setPose(const Pose& pose);  // re-seeds odometry and the estimate (idle only)
    // A pose from the lander's stereo localization (site frame), measured at `measured`.
    // Refused (never applied) when stale or out of range; without a heading (one LED
    // found) only the position is taken.
    Result positionFix(double x_mm, double y_mm, std::optional<double> heading_rad,
                       TimePoint measured);
    Result positionFix(const Pose& pose, TimePoint measured);
    // The operator says the rover is lost (or was moved by hand): the next fix in range is
    // taken however far it jumps from the estimate (FixGate). Stays armed until one is.
    void relocalize();
    // The ground is alive: a keep-alive from the module that commands the drive (the
    // caller decides who that is; see the rosad mobility module).
    void keepAlive();
    // The hub link went away (true) or came back (false).
    void linkChanged(bool lost);

    // Reads the encoders, runs the controller, safety rules and ramp, commands the tracks.
    // Call at least every 20 ms. Returns the commands that ended in this tick.
    std::vector<MotionEvent> tick();

    EngineStatus status() const;
    const EngineConfig& config() const { return config_; }
    bool moving() const { return state_ == State::Moving || state_ == State::Stopping; }

  private:
    MotionInputs inputs() const;
    std::string geofenceViolation(const std::vector<Pose>& path) const;
    bool readEncoders();  // false (and a fault) when the counts jumped beyond the possible
    double distanceFromLander(const Pose& p) const;
    void endCommand(bool succeeded, const std::string& reason);
    // Track travel since the last accepted fix (or set pose), and the estimate's
    // uncertainty radius (FixGate).
    double drivenSinceFix() const { return travel_mm_ - anchorTravel_mm_; }
    double uncertainty_mm() const;

    TrackDrive& drive_;
    Clock& clock_;
    EngineConfig config_;
    Odometry odometry_;
    MotionController controller_;
    SpeedRamp ramp_;
    SpeedAverage average_;
    State state_ = State::Inactive;
    Pose estimate_;
    bool fromLocalization_ = false;
    Pose lastOdometry_;
    TimePoint lastTick_;
    TimePoint lastKeepAlive_;
    bool linkLost_ = false;
    std::optional<std::uint64_t> commandId_;
    std::vector<MotionEvent> events_;
    std::string lastStopReason_;
    std::string fault_;
    std::optional<TimePoint> stoppedRampSince_;  // stopping, with the ramp at zero
    std::optional<EncoderReading> lastReading_;
    // The estimate at each tick of the last few seconds, so a fix measured in the past
    // (the tracker's frames are older than the message) is carried forward by the
    // odometry's motion since then.
    struct Past {
        TimePoint time;
        Pose estimate;
        double travel_mm;
    };
    std::deque<Past> history_;
    // Belt travel of the tracks ((|left| + |right|) / 2, no slip removed: an upper bound of
    // the ground travel) since the engine started, and at the last accepted fix.
    double travel_mm_ = 0.0;
    double anchorTravel_mm_ = 0.0;
    double anchorSigma_mm_ = 0.0;  // the last accepted fix's sigma (0: a set or start pose)
    bool relocalize_ = false;
};

struct EngineStatus {
    Pose pose;                 // the estimate
    TrackSpeeds track_speeds;  // measured ground speeds
    double speed_mm_s = 0.0;   // the CG's measured speed
    double average_speed_mm_s = 0.0;
    Engine::State state = Engine::State::Inactive;
    std::optional<DriveMode> mode;
    std::optional<std::uint64_t> command_id;
    std::optional<std::pair<double, double>> target;  // modes 6, 7
    std::string position_source;                      // "odometry" or "localization"
    double position_uncertainty_mm = 0.0;             // FixGate: the geofence's margin
    double driven_since_fix_mm = 0.0;
    bool relocalize_armed = false;
    double distance_from_lander_mm = 0.0;
    std::string last_stop_reason;
    std::string fault;
};

const char* toString(Engine::State state);  // "inactive", "idle", ... (the wire names)

// The engine's name before the naming pass (issue 14); libs/rosad_mobility still uses it.
using MobilityEngine = Engine;

// Throws InvalidParameter naming the first field of `config` out of its range.
void validate(const EngineConfig& config);

}  // namespace rosa::mobility
