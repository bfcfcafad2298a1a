#pragma once
// Odometry from the track encoders, and the average speed over the last N samples.

#include <deque>
#include <optional>

#include "rosa/mobility/kinematics.h"
#include "rosa/mobility/track_drive.h"

namespace rosa::mobility {

class Odometry {
  public:
    Odometry(const MobilityParameters& parameters, double counts_per_mm, Pose start = {});

    // Integrates the motion since the previous reading (the first one only sets the
    // reference). Belt travel is counts / counts_per_mm; ground travel removes the slip.
    void update(const EncoderReading& reading);
    void reset(Pose pose);
    // Takes `reading` as the new reference without integrating the motion to it.
    void rebase(const EncoderReading& reading) { last_ = reading; }
    void setParameters(const MobilityParameters& parameters);

    Pose pose() const { return pose_; }
    // Ground speeds of the tracks over the last update (mm/s), and the CG's.
    TrackSpeeds trackSpeeds() const { return speeds_; }
    double speed_mm_s() const { return kinematics_.bodyFor(speeds_).forward_mm_s; }
    // Path length travelled by the CG and heading turned since reset (unwrapped, rad).
    double distance_mm() const { return distance_mm_; }
    double turned_rad() const { return turned_rad_; }

  private:
    Kinematics kinematics_;
    double counts_per_mm_;
    Pose pose_;
    std::optional<EncoderReading> last_;
    TrackSpeeds speeds_;
    double distance_mm_ = 0.0;
    double turned_rad_ = 0.0;
};

// Moving average of the last `samples` values (Figure 23's "number of speed samples").
class SpeedAverage {
  public:
    explicit SpeedAverage(int samples);
    void add(double value);
    double value() const;
    void setSamples(int samples);

  private:
    std::size_t samples_;
    std::deque<double> values_;
};

}  // namespace rosa::mobility
