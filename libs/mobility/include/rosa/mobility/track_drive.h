#pragma once
// The track-drive seam: the two track motors with their encoders. The real implementation
// is SocketCanTrackDrive (the AVR motor controllers on CAN), the simulated one
// SimulatedTrackDrive. Speeds here are belt speeds (what the motor turns); slip makes the
// ground speed smaller.

#include <cstdint>
#include <string>

#include "rosa/core/clock.h"
#include "rosa/mobility_protocol/types.h"

namespace rosa::mobility {

struct EncoderReading {
    std::int64_t left_counts = 0;  // cumulative, positive forward
    std::int64_t right_counts = 0;
    TimePoint time{};  // when the counts were sampled
};

struct TrackDriveInfo {
    double counts_per_mm = 0.0;        // encoder counts per mm of belt travel
    double max_belt_speed_mm_s = 0.0;  // the motors' speed limit
    std::string description;
};

class TrackDrive {
  public:
    virtual ~TrackDrive() = default;
    // Commands belt speeds (mm/s). The controllers stop on their own when no command
    // arrives for kCommandTimeout (their watchdog): callers repeat the command every tick.
    virtual void setBeltSpeeds(TrackSpeeds belt) = 0;
    // Commands zero speed at once (the motors then brake at their own limit).
    virtual void stop() = 0;
    virtual EncoderReading readEncoders() = 0;
    // Faults the controllers report (over-current, controller watchdog ...); empty if none.
    virtual std::string fault() const = 0;
    virtual TrackDriveInfo info() const = 0;

    static constexpr Duration kCommandTimeout = std::chrono::milliseconds(250);
};

}  // namespace rosa::mobility
