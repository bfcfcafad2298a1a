#include "rosa/mobility_client/mobility_client.h"

#include <algorithm>

#include "rosa/core/message_types.h"

namespace rosa::mobility_client {

using nlohmann::json;
namespace proto = mobility::protocol;

namespace {

std::string milliseconds(Duration d) {
    return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count()) + " ms";
}

Event::Kind kindOf(std::uint16_t minor) {
    switch (minor) {
        case proto::Refused:
            return Event::Kind::Refused;
        case proto::Done:
            return Event::Kind::Done;
        case proto::Stopped:
            return Event::Kind::Stopped;
        case proto::Config:
            return Event::Kind::Config;
        default:
            return Event::Kind::Accepted;
    }
}

}  // namespace

const char* toString(Event::Kind kind) {
    switch (kind) {
        case Event::Kind::Accepted:
            return "accepted";
        case Event::Kind::Refused:
            return "refused";
        case Event::Kind::Done:
            return "done";
        case Event::Kind::Stopped:
            return "stopped";
        case Event::Kind::Config:
            return "config";
        case Event::Kind::NoAnswer:
            return "no answer";
        case Event::Kind::LinkLost:
            return "link lost";
        case Event::Kind::OtherClient:
            return "other client";
    }
    return "unknown";
}

MobilityClient::MobilityClient(hub::Client& hub, const Clock& clock, ClientOptions options)
    : hub_(hub), clock_(clock), options_(std::move(options)), lastHeard_(clock.now()) {}

bool MobilityClient::subscribe() {
    const bool replies = hub_.subscribe({msg::MobilityReply, std::nullopt, options_.rover});
    const bool status = hub_.subscribe({msg::MobilityStatus, std::nullopt, options_.rover});
    return replies && status;
}

std::uint64_t MobilityClient::send(std::uint16_t minor, json body) {
    const std::uint64_t id = nextId_++;
    body["command_id"] = id;
    const auto sent =
        hub_.send(options_.rover, msg::MobilityCommand, minor, hub::Message::bytes(body.dump()));
    if (sent != hub::SendStatus::Queued)
        throw LinkError(std::string(proto::commandName(minor)) + " not delivered to the rover " +
                        "daemon '" + options_.rover + "' through the hub: " + hub::toString(sent));
    const TimePoint now = clock_.now();
    pending_[id] = {minor, now + options_.replyTimeout};
    if (minor == proto::Drive) {
        if (motions_.empty()) {
            lastHeard_ = now;  // the silence of a motion counts from its start
            nextKeepAlive_ = now;
        }
        motions_[id] = now;
    }
    return id;
}

std::uint64_t MobilityClient::start() {
    return send(proto::Start, json::object());
}
std::uint64_t MobilityClient::stop() {
    return send(proto::Stop, json::object());
}
std::uint64_t MobilityClient::drive(const mobility::DriveCommand& command) {
    return send(proto::Drive, mobility::toJson(command));
}
std::uint64_t MobilityClient::drive(const json& command) {
    return send(proto::Drive, command);
}
std::uint64_t MobilityClient::setParameters(const mobility::MobilityParameters& parameters) {
    return send(proto::SetParameters, {{"parameters", mobility::toJson(parameters)}});
}
std::uint64_t MobilityClient::setAccelerations(const mobility::AccelerationSettings& a) {
    return send(proto::SetAccelerations, {{"accelerations", mobility::toJson(a)}});
}
std::uint64_t MobilityClient::getConfig() {
    return send(proto::GetConfig, json::object());
}
std::uint64_t MobilityClient::setPose(const mobility::Pose& pose) {
    return send(proto::SetPose, {{"x_mm", pose.x_mm},
                                 {"y_mm", pose.y_mm},
                                 {"heading_deg", mobility::radToDeg(pose.heading_rad)}});
}

std::uint64_t MobilityClient::relocalize() {
    return send(proto::Relocalize, json::object());
}

hub::SendStatus MobilityClient::keepAlive() {
    const auto sent = hub_.send(options_.rover, msg::KeepAlive, proto::Alive, {});
    if (sent == hub::SendStatus::Queued)
        ++keepAlivesSent_;
    return sent;
}

bool MobilityClient::handle(const hub::Message& message) {
    if (message.senderName != options_.rover)
        return false;
    if (message.major != msg::MobilityReply && message.major != msg::MobilityStatus)
        return false;
    lastHeard_ = clock_.now();  // any message of the rover's is proof of life
    json body;
    try {
        body = json::parse(message.payloadText());
    } catch (const std::exception&) {
        return false;
    }
    try {
        if (message.major == msg::MobilityStatus) {
            status_ = proto::statusFromJson(body);
            statusDocument_ = std::move(body);
            statusTime_ = clock_.now();
            return true;
        }
        onReply(message.minor, body);
        return true;
    } catch (const std::exception&) {
        return false;  // the rover's own log has what it sent
    }
}

void MobilityClient::onReply(std::uint16_t minor, const json& body) {
    const auto reply = proto::replyFromJson(minor, body);
    Event e;
    e.kind = kindOf(minor);
    e.commandId = reply.command_id;
    e.command = reply.command;
    e.reason = reply.reason;
    e.to = reply.to;
    if (reply.to != hub_.name()) {
        if (minor != proto::Config) {
            e.otherKind = e.kind;
            e.kind = Event::Kind::OtherClient;
            events_.push_back(std::move(e));
        }
        return;
    }
    if (minor == proto::Config)
        config_ = proto::configFromJson(body);
    if (minor == proto::Accepted || minor == proto::Refused || minor == proto::Config)
        pending_.erase(reply.command_id);
    if (minor == proto::Refused || minor == proto::Done || minor == proto::Stopped)
        motions_.erase(reply.command_id);
    events_.push_back(std::move(e));
}

void MobilityClient::poll() {
    const TimePoint now = clock_.now();
    for (auto it = pending_.begin(); it != pending_.end();) {
        if (now < it->second.deadline) {
            ++it;
            continue;
        }
        Event e;
        e.kind = Event::Kind::NoAnswer;
        e.commandId = it->first;
        e.command = proto::commandName(it->second.minor);
        e.reason = "no answer from the rover daemon '" + options_.rover + "' within " +
                   milliseconds(options_.replyTimeout);
        e.to = hub_.name();
        motions_.erase(it->first);
        events_.push_back(std::move(e));
        it = pending_.erase(it);
    }
    const bool wanted = options_.keepAlives == KeepAlives::Always ? hub_.connected() : driving();
    if (!wanted) {
        nextKeepAlive_.reset();
        queueFullSince_.reset();
    } else if (!nextKeepAlive_ || now >= *nextKeepAlive_) {
        const auto sent = keepAlive();
        nextKeepAlive_ = now + options_.keepAlivePeriod;
        if (driving()) {
            if (sent == hub::SendStatus::NoSuchTarget) {
                giveUpMotions("the rover daemon '" + options_.rover + "' is no longer on the hub");
            } else if (sent == hub::SendStatus::QueueFull) {
                if (!queueFullSince_)
                    queueFullSince_ = now;
                if (now - *queueFullSince_ > options_.queueFullGrace)
                    giveUpMotions("keep-alives to the rover daemon do not get through (" +
                                  std::string(hub::toString(sent)) + ")");
            } else if (sent != hub::SendStatus::Queued && hub_.connected()) {
                // A hub that does not answer (Timeout) has already cost requestTimeout.
                giveUpMotions("keep-alives to the rover daemon do not get through (" +
                              std::string(hub::toString(sent)) + ")");
            } else {
                queueFullSince_.reset();
            }
        }
    }
    checkMotionLink(now);
}

void MobilityClient::checkMotionLink(TimePoint now) {
    if (hub_.connected()) {
        hubDownSince_.reset();
    } else if (!hubDownSince_) {
        hubDownSince_ = now;
    }
    if (!driving())
        return;
    if (hubDownSince_ && now - *hubDownSince_ >= options_.hubLostGrace)
        giveUpMotions("lost the link to the hub");
    else if (now - lastHeard_ > options_.roverSilence)
        giveUpMotions("no status from the rover daemon '" + options_.rover + "' for " +
                      milliseconds(options_.roverSilence));
}

void MobilityClient::giveUpMotions(const std::string& reason) {
    for (const auto& [id, since] : motions_) {
        Event e;
        e.kind = Event::Kind::LinkLost;
        e.commandId = id;
        e.command = "drive";
        e.reason = reason;
        e.to = hub_.name();
        events_.push_back(std::move(e));
        pending_.erase(id);
    }
    motions_.clear();
}

std::vector<Event> MobilityClient::takeEvents() {
    std::vector<Event> out(std::make_move_iterator(events_.begin()),
                           std::make_move_iterator(events_.end()));
    events_.clear();
    return out;
}

// ---- the blocking layer ----

namespace {

ClientOptions linkOptions(std::string rover, Duration timeout) {
    ClientOptions o;
    o.rover = std::move(rover);
    o.replyTimeout = timeout;
    o.hubLostGrace = timeout;
    return o;
}

constexpr Duration kReceiveSlice = std::chrono::milliseconds(50);

}  // namespace

MobilityLink::MobilityLink(hub::Client& hub, std::string rover, Clock& clock, Duration timeout)
    : MobilityLink(hub, clock, linkOptions(std::move(rover), timeout)) {}

MobilityLink::MobilityLink(hub::Client& hub, const Clock& clock, ClientOptions options)
    : client_(hub, clock, std::move(options)) {
    client_.subscribe();
}

template <typename Done>
bool MobilityLink::pump(Duration timeout, Done done) {
    const Clock& clock = client_.clock();
    const TimePoint deadline = clock.now() + timeout;
    for (;;) {
        client_.poll();
        for (auto& e : client_.takeEvents())
            events_.push_back(std::move(e));
        while (events_.size() > 1000)
            events_.pop_front();
        if (done())
            return true;
        if (clock.now() >= deadline)
            return false;
        if (auto m = client_.hub().receive(client_.filter(), kReceiveSlice))
            client_.handle(*m);
    }
}

namespace {

// Takes the first event for `id` whose kind is one of `kinds`.
std::optional<Event> take(std::deque<Event>& events, std::uint64_t id,
                          std::initializer_list<Event::Kind> kinds) {
    for (auto it = events.begin(); it != events.end(); ++it) {
        if (it->commandId != id || it->kind == Event::Kind::OtherClient)
            continue;
        if (std::find(kinds.begin(), kinds.end(), it->kind) == kinds.end())
            continue;
        Event e = std::move(*it);
        events.erase(it);
        return e;
    }
    return std::nullopt;
}

const std::string kWhileWaiting =
    " while waiting for the motion to end; the rover stops on its own (its watchdog, or its "
    "own lost hub link)";

}  // namespace

void MobilityLink::accepted(std::uint64_t id, const char* what) {
    std::optional<Event> e;
    const auto answered = [&] {
        e = take(events_, id,
                 {Event::Kind::Accepted, Event::Kind::Refused, Event::Kind::NoAnswer,
                  Event::Kind::LinkLost});
        return e.has_value();
    };
    // The client itself reports NoAnswer after replyTimeout; the margin covers a slow poll.
    if (!pump(client_.options().replyTimeout + std::chrono::seconds(1), answered))
        throw LinkError("no answer from the rover daemon '" + client_.rover() + "' to " + what);
    if (e->kind == Event::Kind::Refused)
        throw LinkError(std::string(what) + " refused: " + e->reason);
    if (e->kind != Event::Kind::Accepted)
        throw LinkError(e->reason);
}

void MobilityLink::start() {
    accepted(client_.start(), "start");
}

void MobilityLink::stop() {
    client_.stop();
}

void MobilityLink::stopAccepted() {
    accepted(client_.stop(), "stop");
}

void MobilityLink::relocalize() {
    accepted(client_.relocalize(), "relocalize");
}

std::uint64_t MobilityLink::driveAccepted(const json& command) {
    const auto id = client_.drive(command);
    accepted(id, "drive");
    return id;
}

std::string MobilityLink::drive(const json& command, Duration limit) {
    return waitMotionEnd(driveAccepted(command), limit);
}

std::string MobilityLink::waitMotionEnd(std::uint64_t id, Duration limit,
                                        const std::function<bool()>& interrupted) {
    std::optional<Event> end;
    bool stopAsked = false;
    const bool ended = pump(limit, [&] {
        end = take(events_, id, {Event::Kind::Done, Event::Kind::Stopped, Event::Kind::LinkLost});
        if (end)
            return true;
        stopAsked = interrupted && interrupted();
        return stopAsked;
    });
    if (stopAsked || !ended) {
        client_.stop();
        throw LinkError(stopAsked ? "interrupted: the rover was told to stop"
                                  : "the drive did not end within " + milliseconds(limit) +
                                        "; the rover was told to stop");
    }
    if (end->kind == Event::Kind::Stopped)
        throw LinkError("motion stopped: " + end->reason);
    if (end->kind == Event::Kind::LinkLost)
        throw LinkError(end->reason + kWhileWaiting);
    return end->reason;
}

std::optional<json> MobilityLink::status(Duration timeout) {
    // Drain to the newest report; wait only if there is none.
    std::optional<json> newest;
    while (auto m = client_.hub().receive({msg::MobilityStatus, std::nullopt, client_.rover()},
                                          newest ? Duration{0} : timeout)) {
        client_.handle(*m);
        if (client_.statusDocument())
            newest = client_.statusDocument();
    }
    return newest;
}

}  // namespace rosa::mobility_client
