#pragma once
// The simulated tracks: each motor follows its commanded belt speed within its speed and
// acceleration limits, stops on its own when commands stop coming (like the AVR
// controllers' watchdog), counts encoder ticks, and the ground moves the rover by the
// belt travel less the true slip, with a little noise. Time comes from the injected clock:
// the state is advanced to clock.now() in fixed 2 ms steps whenever it is read or
// commanded, so a test on a ManualClock runs minutes of motion in milliseconds.

#include <mutex>
#include <random>

#include "rosa/mobility/kinematics.h"
#include "rosa/mobility/track_drive.h"

namespace rosa::mobility {

struct SimulationConfig {
    // The rover as it really is (may differ from the parameters the controller assumes).
    MobilityParameters truth;
    double counts_per_mm = 20.0;               // encoder resolution of the belt
    double max_belt_speed_mm_s = 300.0;        // motor speed limit
    double motor_acceleration_mm_s2 = 1000.0;  // motor acceleration limit (both ways)
    double speed_noise = 0.01;                 // relative std-dev of each track's ground speed
    unsigned seed = 1;
    Pose start;  // true start pose in the global frame
};

class SimulatedTrackDrive final : public TrackDrive {
  public:
    SimulatedTrackDrive(Clock& clock, SimulationConfig config);

    void setBeltSpeeds(TrackSpeeds belt) override;
    void stop() override;
    EncoderReading readEncoders() override;
    std::string fault() const override;
    TrackDriveInfo info() const override;

    // For tests and the simulated localization: where the rover really is.
    Pose truePose();
    TrackSpeeds beltSpeeds();
    // Faults to inject: the tracks stop and fault() names it.
    void injectFault(const std::string& fault);

  private:
    void advanceTo(TimePoint now);

    Clock& clock_;
    SimulationConfig config_;
    Kinematics truth_;
    mutable std::mutex mutex_;
    TimePoint simulated_;
    TimePoint lastCommand_;
    TrackSpeeds commanded_;
    TrackSpeeds belt_;
    double leftBelt_mm_ = 0.0;
    double rightBelt_mm_ = 0.0;
    Pose pose_;
    std::string fault_;
    std::mt19937 random_;
    std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace rosa::mobility
