#include "rosa/tracking/links.h"

#include "rosa/core/message_types.h"
#include "rosa/marker/messages.h"
#include "rosa/mobility/protocol.h"

namespace rosa::tracking {

using nlohmann::json;
using namespace std::chrono_literals;
namespace proto = rosa::mobility::protocol;

void MarkerLink::allOff() {
    for (rosa::Led led : rosa::kAllLeds)
        setLed(led, false, -1);
}

void MarkerLink::setLed(rosa::Led led, bool on, int brightness) {
    if (brightness > 255)
        throw LinkError("marker board: brightness " + std::to_string(brightness) + " is above 255");
    Known& known = known_[static_cast<std::size_t>(led)];
    std::optional<int> level;
    if (brightness >= 0 && known.brightness != brightness)
        level = brightness;
    if (!level && known.on == on)
        return;
    try {
        apply(led, on, level);
    } catch (...) {
        known = {};  // the board may or may not have taken it
        throw;
    }
    // "BM128\r" and "*M1128\r\n": 14 bytes; "OM\r" or "XM\r" and their 8-byte reply: 11.
    if (level) {
        lineBytes_ += 14;
        ++boardCommands_;
        known.brightness = level;
    }
    lineBytes_ += 11;
    ++boardCommands_;
    known.on = on;
}

HubMarkerLink::HubMarkerLink(hub::Client& hub, std::string rover, Duration timeout)
    : hub_(hub), rover_(std::move(rover)), timeout_(timeout) {}

void HubMarkerLink::apply(rosa::Led led, bool on, std::optional<int> brightness) {
    marker::BoardRequest request;
    request.kind = marker::BoardRequest::Kind::Set;
    request.id = nextId_++;
    request.led = led;
    request.on = on;
    request.brightness = brightness;
    const auto status = hub_.send(rover_, msg::MarkerCommand, marker::kSetLed,
                                  hub::Message::bytes(marker::encodeBoardRequest(request)));
    if (status != hub::SendStatus::Queued)
        throw LinkError("marker board: cannot reach '" + rover_ + "': " + hub::toString(status));
    const auto deadline = std::chrono::steady_clock::now() + timeout_;
    while (std::chrono::steady_clock::now() < deadline) {
        auto m = hub_.receive({msg::MarkerState, marker::kCommandResult, rover_}, 50ms);
        if (!m)
            continue;
        marker::BoardEvent event;
        try {
            event = marker::parseBoardEvent(m->minor, m->payloadText());
        } catch (const std::exception&) {
            continue;
        }
        if (event.id != request.id)
            continue;
        if (!event.ok)
            throw LinkError(std::string("marker board refused ") + rosa::ledName(led) + ": " +
                            event.error);
        return;
    }
    throw LinkError("marker board: no answer from '" + rover_ + "' in time");
}

MobilityLink::MobilityLink(hub::Client& hub, std::string rover, Clock& clock, Duration timeout)
    : hub_(hub), rover_(std::move(rover)), clock_(clock), timeout_(timeout) {
    hub_.subscribe({msg::MobilityReply, std::nullopt, rover_});
    hub_.subscribe({msg::MobilityStatus, std::nullopt, rover_});
}

std::uint64_t MobilityLink::send(std::uint16_t minor, json body) {
    const std::uint64_t id = nextId_++;
    body["command_id"] = id;
    const auto status =
        hub_.send(rover_, msg::MobilityCommand, minor, hub::Message::bytes(body.dump()));
    if (status != hub::SendStatus::Queued)
        throw LinkError("rover: cannot reach '" + rover_ + "': " + hub::toString(status));
    return id;
}

void MobilityLink::keepAlive() {
    hub_.send(rover_, msg::KeepAlive, proto::Alive, {});
}

std::optional<std::pair<std::uint16_t, json>> MobilityLink::waitReply(
    std::uint64_t id, std::initializer_list<std::uint16_t> minors, Duration timeout,
    bool keepAlives) {
    const TimePoint deadline = clock_.now() + timeout;
    TimePoint nextAlive = clock_.now();
    TimePoint silentSince = clock_.now();
    while (clock_.now() < deadline) {
        if (keepAlives && clock_.now() >= nextAlive) {
            keepAlive();
            nextAlive = clock_.now() + fromSeconds(0.2);
        }
        if (!hub_.connected()) {
            if (clock_.now() - silentSince > timeout_)
                throw LinkError("rover: the hub link is down");
        } else {
            silentSince = clock_.now();
        }
        auto m = hub_.receive({msg::MobilityReply, std::nullopt, rover_}, 50ms);
        if (!m)
            continue;
        json body;
        try {
            body = json::parse(m->payloadText());
        } catch (const std::exception&) {
            continue;
        }
        if (body.value("to", std::string()) != hub_.name() ||
            body.value("command_id", std::uint64_t{0}) != id)
            continue;
        for (auto minor : minors)
            if (minor == m->minor)
                return std::pair{m->minor, body};
    }
    return std::nullopt;
}

void MobilityLink::accepted(std::uint16_t minor, const json& body) {
    const auto id = send(minor, body);
    const auto r = waitReply(id, {proto::Accepted, proto::Refused}, timeout_, false);
    if (!r)
        throw LinkError("rover: no answer from '" + rover_ + "'");
    if (r->first == proto::Refused)
        throw LinkError(std::string("rover refused ") + proto::commandName(minor) + ": " +
                        r->second.value("reason", std::string("?")));
}

void MobilityLink::start() {
    accepted(proto::Start, json::object());
}

void MobilityLink::stop() {
    send(proto::Stop, json::object());
}

std::string MobilityLink::drive(const json& command, Duration limit) {
    const auto id = send(proto::Drive, command);
    const auto r = waitReply(id, {proto::Accepted, proto::Refused}, timeout_, true);
    if (!r)
        throw LinkError("rover: no answer to the drive command");
    if (r->first == proto::Refused)
        throw LinkError("rover refused the drive: " + r->second.value("reason", std::string("?")));
    const auto end = waitReply(id, {proto::Done, proto::Stopped}, limit, true);
    if (!end) {
        stop();
        throw LinkError("rover: the drive did not end in time; told it to stop");
    }
    if (end->first == proto::Stopped)
        throw LinkError("rover stopped early: " + end->second.value("reason", std::string("?")));
    return end->second.value("reason", std::string());
}

std::optional<json> MobilityLink::status(Duration timeout) {
    std::optional<json> newest;
    // Drain to the newest report; wait only if there is none.
    while (auto m = hub_.receive({msg::MobilityStatus, std::nullopt, rover_},
                                 newest ? Duration{0} : timeout)) {
        try {
            newest = json::parse(m->payloadText());
        } catch (const std::exception&) {
        }
    }
    return newest;
}

}  // namespace rosa::tracking
