#pragma once
// The rover camera's hub messages (docs/camera-protocol.md, byte by byte): the minors and
// payloads of the majors CameraCommand (ground -> rosad's camera module, unicast, JSON)
// and CameraImage (camera module -> subscribers, published latest-only: binary frames and
// a JSON status). One source for the module, ROSA Vision and `rosa vision`.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rosa::camera_protocol {

enum CommandMinor : std::uint16_t {
    Start = 1,        // {"rate_hz", "width", "height", "quality"}, each optional
    Stop = 2,         // {}: the camera is turned off
    QueryStatus = 3,  // {}: answered by a Status publication
};

enum ImageMinor : std::uint16_t {
    Frame = 1,   // binary: a 64-byte header, then the JPEG (encodeFrame)
    Status = 2,  // JSON: the module's state (statusToJson)
};

// What a Start asks for. Limits: rate 0.1..30 Hz, 16..4096 pixels a side, quality 1..100.
struct StreamSettings {
    double rateHz = 5;
    int width = 640;
    int height = 480;
    int quality = 80;
    bool operator==(const StreamSettings& o) const {
        return rateHz == o.rateHz && width == o.width && height == o.height && quality == o.quality;
    }
};
// Fields absent from `j` keep the value in `defaults`. std::invalid_argument naming the
// field that is not a number or out of its range.
StreamSettings settingsFromJson(const nlohmann::json& j, const StreamSettings& defaults);
nlohmann::json toJson(const StreamSettings& settings);
// Throws std::invalid_argument as above.
void validate(const StreamSettings& settings);

// The rover's odometry pose when the frame was taken (the mobility module's MobilityStatus).
struct FramePose {
    bool valid = false;  // false: no odometry yet (no mobility module, or not heard from)
    double xMm = 0;
    double yMm = 0;
    double headingDeg = 0;
};

struct FrameHeader {
    // Counts every frame the module captured since rosad started (never reset, so a gap
    // is a frame lost on the way).
    std::uint64_t sequence = 0;
    std::int64_t captureTimeUs = 0;  // microseconds since the Unix epoch (the rover's clock)
    std::uint16_t width = 0;         // of the JPEG image
    std::uint16_t height = 0;
    std::uint8_t quality = 0;  // JPEG quality used
    FramePose pose;
};

constexpr std::size_t kFrameHeaderBytes = 64;
constexpr char kFrameMagic[4] = {'R', 'C', 'F', '1'};

struct CameraFrame {
    FrameHeader header;
    std::vector<std::uint8_t> jpeg;
};

class FrameError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

std::vector<std::uint8_t> encodeFrame(const FrameHeader& header,
                                      const std::vector<std::uint8_t>& jpeg);
// FrameError saying what is wrong (short, bad magic, lengths that disagree, no JPEG).
CameraFrame decodeFrame(const std::vector<std::uint8_t>& payload);

// The Status document, as the module publishes it and the ground reads it.
struct CameraStatus {
    std::string state = "off";  // "off", "streaming", "failed" (retrying)
    std::string reason;         // why it failed, or what the driver refused
    std::string source;         // "V4L2 device 0", "simulated rover camera"
    StreamSettings settings;    // asked for
    int deliveredWidth = 0;     // what the camera delivers (0 until the first frame)
    int deliveredHeight = 0;
    std::uint64_t sequence = 0;  // the last frame's
    std::uint64_t framesSent = 0;
    std::uint64_t failures = 0;  // times the camera failed to open or stopped delivering
    double cpuSeconds = 0;       // the capture thread's CPU time so far
};
nlohmann::json statusToJson(const CameraStatus& status);
// std::invalid_argument naming a missing or wrong field.
CameraStatus statusFromJson(const nlohmann::json& j);

}  // namespace rosa::camera_protocol
