#include "rosa/camera_client/camera_client.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "rosa/core/message_types.h"

namespace rosa::camera_client {

namespace cam = camera_protocol;
using nlohmann::json;

CameraClient::CameraClient(hub::Client& hub, std::string rover)
    : hub_(hub), rover_(std::move(rover)) {}

hub::Filter CameraClient::filter() const {
    return {msg::CameraImage, std::nullopt, rover_};
}

bool CameraClient::subscribe() {
    return hub_.subscribe({msg::CameraImage, std::nullopt, rover_});
}

void CameraClient::send(std::uint16_t minor, const json& body) {
    const auto status =
        hub_.send(rover_, msg::CameraCommand, minor, hub::Message::bytes(body.dump()));
    if (status != hub::SendStatus::Queued)
        throw CameraLinkError("cannot reach the rover daemon '" + rover_ +
                              "' through the hub: " + hub::toString(status));
}

void CameraClient::start(double rateHz) {
    cam::StreamSettings settings;
    settings.rateHz = rateHz;
    cam::validate(settings);
    send(cam::Start, {{"rate_hz", rateHz}});
    if (!receiving_)
        stats_ = {};
    receiving_ = true;
}

void CameraClient::stop() {
    receiving_ = false;
    send(cam::Stop, json::object());
}

void CameraClient::queryStatus() {
    send(cam::QueryStatus, json::object());
}

CameraEvent CameraClient::handle(const hub::Message& message) {
    if (message.major != msg::CameraImage || message.senderName != rover_)
        return std::monostate{};
    if (message.minor == cam::Status) {
        json status;
        try {
            status = json::parse(message.payloadText());
        } catch (const json::exception& e) {
            throw std::invalid_argument(std::string("camera status is not JSON: ") + e.what());
        }
        return cam::statusFromJson(status);
    }
    if (message.minor != cam::Frame || !receiving_)
        return std::monostate{};
    CameraFrame frame = cam::decodeFrame(message.payload);
    const std::uint64_t sequence = frame.header.sequence;
    if (stats_.lastSequence && sequence > *stats_.lastSequence + 1)
        stats_.dropped += sequence - *stats_.lastSequence - 1;
    stats_.lastSequence = sequence;
    ++stats_.framesReceived;
    const auto nowUs = std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
    stats_.latencyMs = static_cast<double>(nowUs - frame.header.captureTimeUs) / 1000.0;
    return frame;
}

CameraEvent CameraClient::receive(Duration timeout) {
    auto message = hub_.receive(filter(), timeout);
    if (!message)
        return std::monostate{};
    return handle(*message);
}

}  // namespace rosa::camera_client
