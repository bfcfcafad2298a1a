#pragma once
// The seven drive modes (thesis section 3.2) and the controller that runs one of them.
// docs/mobility.md explains each mode with its conventions and a diagram.
//
// Modes 1-5 measure their progress with odometry (as the thesis does); modes 6 and 7
// close the loop on the pose estimate (the lander's stereo localization when fixes come,
// odometry in between and otherwise), re-planning from it on every tick.

#include <optional>
#include <string>
#include <vector>

#include "rosa/mobility/kinematics.h"
#include "rosa/mobility_protocol/drive_command.h"

namespace rosa::mobility {

// What a controller needs to know each tick.
struct MotionInputs {
    Pose odometry;                      // encoder-only pose
    double odometry_distance_mm = 0.0;  // path length since odometry reset
    double odometry_turned_rad = 0.0;   // unwrapped heading change since odometry reset
    Pose estimate;                      // best pose: localization fixes + odometry
};

struct MotionLimits {
    double max_track_speed_mm_s = 300.0;  // ground speed a track may be asked for
    double arrival_tolerance_mm = 20.0;   // modes 6, 7: "there" within this distance
};

// Result of planning a command: refused with a reason, or accepted with the path it will
// take (for the geofence; empty for the open-ended modes 1 and 2).
struct Plan {
    bool accepted = false;
    std::string reason;
    std::vector<Pose> path;  // sampled every ~20 mm / ~2 deg from the start pose
    bool openEnded = false;  // 1, 2 and 4 run until stopped
};

class MotionController {
  public:
    MotionController(const MobilityParameters& parameters, const AccelerationSettings& accel,
                     const MotionLimits& limits);

    Plan plan(const DriveCommand& command, const MotionInputs& now) const;
    // Starts a command plan() accepted.
    void start(const DriveCommand& command, const MotionInputs& now);

    struct Output {
        TrackSpeeds ground;  // desired ground speeds before the acceleration ramp
        bool finished = false;
        bool succeeded = true;
        std::string result;  // why it finished ("reached the target 4 mm away", ...)
    };
    Output update(const MotionInputs& now);

    bool active() const { return active_; }
    const DriveCommand& command() const { return command_; }
    void cancel() { active_ = false; }

  private:
    Output arcStep(const Pose& estimate, double direction);
    double brake(double remaining, double decel, double cruise, double creep) const;
    TrackSpeeds fit(BodyVelocity body) const;  // scaled to the track speed limit

    Kinematics kinematics_;
    AccelerationSettings accel_;
    MotionLimits limits_;
    DriveCommand command_;
    bool active_ = false;
    MotionInputs startInputs_;
    bool facing_ = false;  // mode 7: the turn phase is over
    double lastRemaining_ = 0.0;
    double closest_ = 0.0;
};

// Limits every change of the track speeds to the acceleration settings. Both tracks are
// ramped in step (the slower one stretched to the faster's time), so a turn keeps its
// radius while it speeds up or slows down.
class SpeedRamp {
  public:
    explicit SpeedRamp(const AccelerationSettings& accel) : accel_(accel) {}
    TrackSpeeds step(TrackSpeeds target, double dt_s);
    TrackSpeeds current() const { return current_; }
    void setAccelerations(const AccelerationSettings& accel) { accel_ = accel; }
    void reset() { current_ = {}; }
    // Distance (mm) the CG needs to stop from `speed` at the slower deceleration.
    double stoppingDistance(double speed_mm_s) const;

  private:
    AccelerationSettings accel_;
    TrackSpeeds current_;
};

}  // namespace rosa::mobility
