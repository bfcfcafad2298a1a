#pragma once
// The real track drives: the two AVR128 motor controllers on the rover's CAN bus, through
// Linux SocketCAN (a raw CAN socket bound to an interface such as "can0"). Frames are the
// ones of can_frames.h. This adapter only runs against the real controllers (or a vcan
// interface with something answering on it); the suite's tests exercise the frame codec,
// and the simulation stands in for the hardware.

#include <mutex>
#include <optional>

#include "rosa/mobility/can_frames.h"
#include "rosa/mobility/track_drive.h"

namespace rosa::mobility {

struct SocketCanConfig {
    std::string interface = "can0";
    double counts_per_mm = 20.0;
    double max_belt_speed_mm_s = 300.0;
    Duration status_timeout = std::chrono::milliseconds(100);  // no status: a fault
};

class SocketCanTrackDrive final : public TrackDrive {
  public:
    // Opens and binds the socket; throws std::runtime_error naming the interface and the
    // system's reason.
    SocketCanTrackDrive(Clock& clock, SocketCanConfig config);
    ~SocketCanTrackDrive() override;
    SocketCanTrackDrive(const SocketCanTrackDrive&) = delete;
    SocketCanTrackDrive& operator=(const SocketCanTrackDrive&) = delete;

    void setBeltSpeeds(TrackSpeeds belt) override;
    void stop() override;
    EncoderReading readEncoders() override;
    std::string fault() const override;
    TrackDriveInfo info() const override;

  private:
    void send(const can::Frame& frame);
    void drain();

    struct Track {
        std::optional<std::int32_t> lastRaw;
        std::int64_t counts = 0;
        std::uint8_t flags = 0;
        TimePoint lastStatus{};
    };

    Clock& clock_;
    SocketCanConfig config_;
    int socket_ = -1;
    mutable std::mutex mutex_;
    std::uint8_t sequence_ = 0;
    Track left_, right_;
    std::string fault_;
    TimePoint opened_;
};

}  // namespace rosa::mobility
