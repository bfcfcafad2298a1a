#include "rosa/camera_protocol/protocol.h"

#include <cmath>
#include <cstring>

namespace rosa::camera_protocol {
namespace {

using nlohmann::json;

template <typename T>
void put(std::vector<std::uint8_t>& out, std::size_t at, T value) {
    // Little-endian, whatever the host (the rover and the ground may differ).
    std::uint64_t bits = 0;
    static_assert(sizeof(T) <= sizeof(bits));
    std::memcpy(&bits, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i)
        out[at + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

template <typename T>
T get(const std::vector<std::uint8_t>& in, std::size_t at) {
    std::uint64_t bits = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
        bits |= static_cast<std::uint64_t>(in[at + i]) << (8 * i);
    T value;
    std::memcpy(&value, &bits, sizeof(T));
    return value;
}

double number(const json& j, const char* key, double fallback, double low, double high,
              bool whole) {
    const auto it = j.find(key);
    if (it == j.end())
        return fallback;
    if (!it->is_number() || (whole && !it->is_number_integer()))
        throw std::invalid_argument(std::string("camera: \"") + key + "\" must be " +
                                    (whole ? "a whole number" : "a number"));
    const double v = it->get<double>();
    if (!(v >= low && v <= high))
        throw std::invalid_argument(std::string("camera: \"") + key + "\" must be " +
                                    json(low).dump() + ".." + json(high).dump() + ", not " +
                                    it->dump());
    return v;
}

}  // namespace

void validate(const StreamSettings& s) {
    settingsFromJson(toJson(s), s);
}

StreamSettings settingsFromJson(const json& j, const StreamSettings& defaults) {
    if (!j.is_object())
        throw std::invalid_argument("camera: the settings must be a JSON object");
    for (const auto& item : j.items()) {
        if (item.key() != "rate_hz" && item.key() != "width" && item.key() != "height" &&
            item.key() != "quality")
            throw std::invalid_argument("camera: unknown setting \"" + item.key() + "\"");
    }
    StreamSettings s;
    s.rateHz = number(j, "rate_hz", defaults.rateHz, 0.1, 30, false);
    s.width = static_cast<int>(number(j, "width", defaults.width, 16, 4096, true));
    s.height = static_cast<int>(number(j, "height", defaults.height, 16, 4096, true));
    s.quality = static_cast<int>(number(j, "quality", defaults.quality, 1, 100, true));
    return s;
}

json toJson(const StreamSettings& s) {
    return {
        {"rate_hz", s.rateHz}, {"width", s.width}, {"height", s.height}, {"quality", s.quality}};
}

std::vector<std::uint8_t> encodeFrame(const FrameHeader& h, const std::vector<std::uint8_t>& jpeg) {
    std::vector<std::uint8_t> out(kFrameHeaderBytes + jpeg.size(), 0);
    std::memcpy(out.data(), kFrameMagic, 4);
    put<std::uint16_t>(out, 4, static_cast<std::uint16_t>(kFrameHeaderBytes));
    put<std::uint16_t>(out, 6, h.pose.valid ? 1 : 0);
    put<std::uint64_t>(out, 8, h.sequence);
    put<std::int64_t>(out, 16, h.captureTimeUs);
    put<std::uint16_t>(out, 24, h.width);
    put<std::uint16_t>(out, 26, h.height);
    out[28] = h.quality;
    put<double>(out, 32, h.pose.xMm);
    put<double>(out, 40, h.pose.yMm);
    put<double>(out, 48, h.pose.headingDeg);
    put<std::uint32_t>(out, 56, static_cast<std::uint32_t>(jpeg.size()));
    std::memcpy(out.data() + kFrameHeaderBytes, jpeg.data(), jpeg.size());
    return out;
}

CameraFrame decodeFrame(const std::vector<std::uint8_t>& in) {
    if (in.size() < kFrameHeaderBytes)
        throw FrameError("camera frame: " + std::to_string(in.size()) +
                         " bytes, shorter than its 64-byte header");
    if (std::memcmp(in.data(), kFrameMagic, 4) != 0)
        throw FrameError("camera frame: does not start with \"RCF1\"");
    const auto headerBytes = get<std::uint16_t>(in, 4);
    if (headerBytes < kFrameHeaderBytes || headerBytes > in.size())
        throw FrameError("camera frame: header length " + std::to_string(headerBytes) +
                         " is not 64.." + std::to_string(in.size()));
    const auto flags = get<std::uint16_t>(in, 6);
    CameraFrame f;
    f.header.sequence = get<std::uint64_t>(in, 8);
    f.header.captureTimeUs = get<std::int64_t>(in, 16);
    f.header.width = get<std::uint16_t>(in, 24);
    f.header.height = get<std::uint16_t>(in, 26);
    f.header.quality = in[28];
    f.header.pose.valid = (flags & 1) != 0;
    f.header.pose.xMm = get<double>(in, 32);
    f.header.pose.yMm = get<double>(in, 40);
    f.header.pose.headingDeg = get<double>(in, 48);
    const auto jpegBytes = get<std::uint32_t>(in, 56);
    if (jpegBytes != in.size() - headerBytes)
        throw FrameError("camera frame: says " + std::to_string(jpegBytes) +
                         " JPEG bytes but carries " + std::to_string(in.size() - headerBytes));
    if (f.header.width == 0 || f.header.height == 0)
        throw FrameError("camera frame: image size 0");
    if (f.header.pose.valid &&
        !(std::isfinite(f.header.pose.xMm) && std::isfinite(f.header.pose.yMm) &&
          std::isfinite(f.header.pose.headingDeg)))
        throw FrameError("camera frame: pose is not finite");
    if (jpegBytes < 4 || in[headerBytes] != 0xFF || in[headerBytes + 1] != 0xD8)
        throw FrameError("camera frame: the image is not a JPEG (no FF D8 start)");
    f.jpeg.assign(in.begin() + headerBytes, in.end());
    return f;
}

json statusToJson(const CameraStatus& s) {
    return {{"state", s.state},
            {"reason", s.reason},
            {"source", s.source},
            {"settings", toJson(s.settings)},
            {"delivered_width", s.deliveredWidth},
            {"delivered_height", s.deliveredHeight},
            {"sequence", s.sequence},
            {"frames_sent", s.framesSent},
            {"failures", s.failures},
            {"cpu_seconds", std::round(s.cpuSeconds * 1000) / 1000}};
}

CameraStatus statusFromJson(const json& j) {
    try {
        CameraStatus s;
        s.state = j.at("state").get<std::string>();
        s.reason = j.at("reason").get<std::string>();
        s.source = j.at("source").get<std::string>();
        s.settings = settingsFromJson(j.at("settings"), StreamSettings{});
        s.deliveredWidth = j.at("delivered_width").get<int>();
        s.deliveredHeight = j.at("delivered_height").get<int>();
        s.sequence = j.at("sequence").get<std::uint64_t>();
        s.framesSent = j.at("frames_sent").get<std::uint64_t>();
        s.failures = j.at("failures").get<std::uint64_t>();
        s.cpuSeconds = j.at("cpu_seconds").get<double>();
        return s;
    } catch (const json::exception& e) {
        throw std::invalid_argument(std::string("camera status: ") + e.what());
    }
}

}  // namespace rosa::camera_protocol
