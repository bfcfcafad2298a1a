#pragma once
// The real track drives: the two AVR128 motor controllers on the rover's CAN bus, through
// Linux SocketCAN (a raw CAN socket bound to an interface such as "can0"). Frames are the
// ones of can_frames.h (docs/can-frames.md). The bus is a file descriptor carrying one
// `struct can_frame` per read and write: a raw CAN socket in service, or, through the
// second constructor, any socket that keeps record boundaries (tests/socketcan runs the
// drive over a socketpair(AF_UNIX, SOCK_SEQPACKET) against fake motor controllers, and
// over vcan where the kernel has it).
//
// Fail closed: a controller whose status stops for status_timeout, or that reports
// over-current or an encoder fault, or a bus the drive cannot write to or read from, is a
// fault(), and the engine then stops the rover. A malformed frame is counted and ignored
// (another node's frame on the bus must not stop the rover; a controller that only sends
// malformed frames is a silent one and times out).

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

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
    // Opens and binds a raw CAN socket on config.interface, receiving only the
    // controllers' status frames; throws std::runtime_error naming the interface and the
    // system's reason.
    SocketCanTrackDrive(Clock& clock, SocketCanConfig config);
    // Takes an open bus (closed by the destructor; made non-blocking here). No filter is
    // set: frames that are not a controller's status are ignored. config.interface only
    // names the bus in messages. std::invalid_argument for a negative descriptor.
    SocketCanTrackDrive(Clock& clock, SocketCanConfig config, int busFd);
    ~SocketCanTrackDrive() override;
    SocketCanTrackDrive(const SocketCanTrackDrive&) = delete;
    SocketCanTrackDrive& operator=(const SocketCanTrackDrive&) = delete;

    void setBeltSpeeds(TrackSpeeds belt) override;
    void stop() override;
    EncoderReading readEncoders() override;
    std::string fault() const override;
    TrackDriveInfo info() const override;

    // Frames read that were not valid controller frames (wrong size or DLC, unknown
    // identifier or node ...), and why the last one was refused.
    std::uint64_t malformedFrames() const;
    std::string lastMalformedFrame() const;

  private:
    void send(const can::Frame& frame);  // a failure is a bus fault, not an exception
    void drain();
    void malformed(const std::string& why);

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
    std::string busFault_;  // the last write or read error; cleared by the next good status
    std::uint64_t malformedFrames_ = 0;
    std::string lastMalformed_;
    TimePoint opened_;
};

}  // namespace rosa::mobility
