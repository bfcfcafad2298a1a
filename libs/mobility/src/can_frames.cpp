#include "rosa/mobility/can_frames.h"

#include <cmath>
#include <cstdio>

namespace rosa::mobility::can {
namespace {

std::string hexId(std::uint32_t id) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%03X", id);
    return text;
}

std::int16_t speedField(double speed_mm_s) {
    if (!std::isfinite(speed_mm_s) || std::abs(speed_mm_s) > kMaxSpeed_mm_s)
        throw FrameError("speed " + std::to_string(speed_mm_s) +
                         " mm/s does not fit a CAN speed field (+-3276.7 mm/s)");
    return static_cast<std::int16_t>(std::lround(speed_mm_s / kSpeedUnit_mm_s));
}

void put16(Frame& f, int at, std::int16_t v) {
    const auto u = static_cast<std::uint16_t>(v);
    f.data[at] = static_cast<std::uint8_t>(u >> 8);
    f.data[at + 1] = static_cast<std::uint8_t>(u & 0xFF);
}

std::int16_t get16(const Frame& f, int at) {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>(f.data[at] << 8 | f.data[at + 1]));
}

Node nodeOf(std::uint32_t id, std::uint32_t base) {
    const std::uint32_t n = id - base;
    if (n == 1)
        return Node::Left;
    if (n == 2)
        return Node::Right;
    throw FrameError("CAN frame " + hexId(id) + " addresses unknown motor node " +
                     std::to_string(n) + " (1 = left, 2 = right)");
}

void requireDlc(const Frame& f, std::uint8_t dlc, const char* what) {
    if (f.dlc != dlc)
        throw FrameError(std::string(what) + " frame " + hexId(f.id) + " has DLC " +
                         std::to_string(f.dlc) + ", expected " + std::to_string(dlc));
}

}  // namespace

Frame encode(const SpeedCommand& command) {
    Frame f;
    f.id = kSpeedCommandBase + static_cast<std::uint32_t>(command.node);
    f.dlc = 4;
    put16(f, 0, speedField(command.speed_mm_s));
    f.data[2] = command.sequence;
    f.data[3] = command.enable ? kFlagEnable : 0;
    return f;
}

Frame encode(const MotorStatus& status) {
    Frame f;
    f.id = kStatusBase + static_cast<std::uint32_t>(status.node);
    f.dlc = 8;
    const auto counts = static_cast<std::uint32_t>(status.encoder_counts);
    for (int i = 0; i < 4; ++i)
        f.data[i] = static_cast<std::uint8_t>(counts >> (24 - 8 * i));
    put16(f, 4, speedField(status.speed_mm_s));
    f.data[6] = status.flags;
    f.data[7] = status.sequence;
    return f;
}

Frame encode(const EmergencyStop& stop) {
    Frame f;
    f.id = kEmergencyStopId;
    f.dlc = 1;
    f.data[0] = static_cast<std::uint8_t>(stop.reason);
    return f;
}

Decoded decode(const Frame& frame) {
    if (frame.id > 0x7FF)
        throw FrameError("CAN identifier " + hexId(frame.id) +
                         " is not a standard 11-bit data frame identifier");
    if (frame.dlc > 8)
        throw FrameError("CAN frame " + hexId(frame.id) + " has DLC > 8");
    if (frame.id == kEmergencyStopId) {
        requireDlc(frame, 1, "emergency stop");
        if (frame.data[0] < 1 || frame.data[0] > 4)
            throw FrameError("emergency stop frame has unknown reason code " +
                             std::to_string(frame.data[0]));
        return EmergencyStop{static_cast<StopReason>(frame.data[0])};
    }
    if (frame.id > kSpeedCommandBase && frame.id < kSpeedCommandBase + 0x10) {
        requireDlc(frame, 4, "speed command");
        SpeedCommand c;
        c.node = nodeOf(frame.id, kSpeedCommandBase);
        c.speed_mm_s = get16(frame, 0) * kSpeedUnit_mm_s;
        c.sequence = frame.data[2];
        if (frame.data[3] & ~kFlagEnable)
            throw FrameError("speed command frame " + hexId(frame.id) + " sets reserved flag bits");
        c.enable = (frame.data[3] & kFlagEnable) != 0;
        return c;
    }
    if (frame.id > kStatusBase && frame.id < kStatusBase + 0x10) {
        requireDlc(frame, 8, "motor status");
        MotorStatus s;
        s.node = nodeOf(frame.id, kStatusBase);
        std::uint32_t counts = 0;
        for (int i = 0; i < 4; ++i)
            counts = counts << 8 | frame.data[i];
        s.encoder_counts = static_cast<std::int32_t>(counts);
        s.speed_mm_s = get16(frame, 4) * kSpeedUnit_mm_s;
        s.flags = frame.data[6];
        s.sequence = frame.data[7];
        return s;
    }
    throw FrameError("CAN identifier " + hexId(frame.id) + " is not a motor-controller frame");
}

std::string toString(const Frame& frame) {
    char text[40];
    int n = std::snprintf(text, sizeof text, "%03X#", frame.id);
    for (int i = 0; i < frame.dlc && i < 8; ++i)
        n += std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), "%02X",
                           frame.data[static_cast<std::size_t>(i)]);
    return text;
}

}  // namespace rosa::mobility::can
