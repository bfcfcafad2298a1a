#pragma once
// The CAN frames between the rover PC and the two AVR128 motor controllers (one per
// track). The thesis does not give the original frames; this suite defines them, byte by
// byte, in docs/can-frames.md. Standard 11-bit identifiers, 500 kbit/s, big-endian fields.
//
//   0x010           PC -> all   emergency stop, DLC 1: reason code
//   0x100 + node    PC -> node  speed command, DLC 4: int16 speed (0.1 mm/s), seq, flags
//   0x180 + node    node -> PC  status every 10 ms, DLC 8: int32 encoder counts,
//                               int16 measured speed (0.1 mm/s), flags, echoed seq
// node: 1 = left track, 2 = right track.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <variant>

namespace rosa::mobility::can {

struct Frame {
    std::uint32_t id = 0;  // 11-bit standard identifier
    std::uint8_t dlc = 0;
    std::array<std::uint8_t, 8> data{};
};

enum class Node : std::uint8_t { Left = 1, Right = 2 };

constexpr std::uint32_t kEmergencyStopId = 0x010;
constexpr std::uint32_t kSpeedCommandBase = 0x100;
constexpr std::uint32_t kStatusBase = 0x180;
constexpr double kSpeedUnit_mm_s = 0.1;
constexpr double kMaxSpeed_mm_s = 32767 * kSpeedUnit_mm_s;

// Speed command flags.
constexpr std::uint8_t kFlagEnable = 0x01;  // 0: the controller brakes to zero and holds
// Status flags.
constexpr std::uint8_t kStatusEnabled = 0x01;
constexpr std::uint8_t kStatusOverCurrent = 0x02;
constexpr std::uint8_t kStatusCommandTimeout = 0x04;  // no command for 250 ms: stopped
constexpr std::uint8_t kStatusEncoderFault = 0x08;

enum class StopReason : std::uint8_t { Operator = 1, Watchdog = 2, Geofence = 3, Shutdown = 4 };

struct SpeedCommand {
    Node node = Node::Left;
    double speed_mm_s = 0.0;  // belt speed, rounded to 0.1 mm/s
    std::uint8_t sequence = 0;
    bool enable = true;
};

struct MotorStatus {
    Node node = Node::Left;
    std::int32_t encoder_counts = 0;  // wraps around; the reader unwraps
    double speed_mm_s = 0.0;
    std::uint8_t flags = 0;
    std::uint8_t sequence = 0;  // of the last speed command the node took
};

struct EmergencyStop {
    StopReason reason = StopReason::Operator;
};

class FrameError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Throw FrameError when a value does not fit its field (speed beyond +-3276.7 mm/s, NaN).
Frame encode(const SpeedCommand& command);
Frame encode(const MotorStatus& status);
Frame encode(const EmergencyStop& stop);

using Decoded = std::variant<SpeedCommand, MotorStatus, EmergencyStop>;
// Throws FrameError naming the identifier and what is wrong (unknown identifier or node,
// wrong length, extended or remote frame bits set in id, unknown reason code).
Decoded decode(const Frame& frame);

// Hex dump "180#00000010FFF60100" (candump's compact form), for logs and docs.
std::string toString(const Frame& frame);

}  // namespace rosa::mobility::can
