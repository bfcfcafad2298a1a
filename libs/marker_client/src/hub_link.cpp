#include "rosa/marker_client/hub_link.h"

#include <algorithm>

#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"

namespace rosa::marker_client {

using namespace std::chrono_literals;

namespace {

std::uint16_t minorOf(const marker::BoardRequest& request) {
    return request.kind == marker::BoardRequest::Kind::Set ? marker::kSetLed : marker::kQueryBoard;
}

}  // namespace

HubMarkerLink::HubMarkerLink(hub::Client& hub, std::string rover, Duration timeout)
    : hub_(&hub), rover_(std::move(rover)), timeout_(timeout) {}

HubMarkerLink::HubMarkerLink(HubLinkOptions options)
    : options_(std::move(options)), rover_(options_->rover), timeout_(options_->timeout) {}

HubMarkerLink::~HubMarkerLink() {
    close();
}

void HubMarkerLink::open() {
    close();
    const std::string where =
        options_ ? options_->hub.host + ":" + std::to_string(options_->hub.port) : "the hub";
    try {
        if (options_) {
            if (options_->secretFile.empty())
                throw std::runtime_error("choose the hub's secret file");
            if (options_->hub.port == 0)
                throw std::runtime_error("the hub port must be 1..65535");
            hub::ClientOptions client;
            client.hub = options_->hub;
            client.secret = hub::readSecretFile(options_->secretFile);
            client.moduleName = options_->moduleName;
            owned_ = std::make_unique<hub::Client>(client);
            owned_->connect();
            hub_ = owned_.get();
            rover_ = options_->rover;
        }
        if (rover_.empty()) {
            const auto found = hub_->discover(msg::MarkerCommand, hub::Service::Role::Accepts);
            if (found.empty())
                throw std::runtime_error("no module on the hub drives a marker board");
            rover_ = found.front().name;
        } else {
            const auto modules = hub_->listModules();
            const bool present = std::any_of(modules.begin(), modules.end(),
                                             [&](const auto& m) { return m.name == rover_; });
            if (!present)
                throw std::runtime_error("\"" + rover_ +
                                         "\" is not on the hub (is rosad running?)");
        }
        hub_->subscribe({msg::MarkerState, marker::kBoardState, rover_});
        watchFd(hub_->eventFd());
        watching_ = true;
    } catch (const std::exception& error) {
        close();
        throw LinkError("Cannot reach the board through the hub at " + where + ": " + error.what());
    }
    marker::BoardRequest query;
    query.kind = marker::BoardRequest::Kind::Query;
    submit(query);  // rosad answers with the board's state
}

void HubMarkerLink::close() {
    boardPort_.clear();
    if (watching_ && hub_) {
        unwatchFd(hub_->eventFd());
        if (!options_)  // the caller's client: leave it as it was given
            hub_->unsubscribe({msg::MarkerState, marker::kBoardState, rover_});
    }
    watching_ = false;
    if (!options_)
        return;  // the caller's client stays as it is
    if (owned_)
        owned_->close();
    owned_.reset();
    hub_ = nullptr;
}

std::string HubMarkerLink::location() const {
    std::string text = rover_;
    text += options_ ? " on " + options_->hub.host + ":" + std::to_string(options_->hub.port)
                     : std::string(" through the hub");
    if (!boardPort_.empty())
        text += " (board on " + boardPort_ + ")";
    return text;
}

std::string HubMarkerLink::silenceHint() const {
    return rover_ +
           " stopped sending the board's state: is rosad running, and the hub "
           "reachable?";
}

void HubMarkerLink::noteBoardPort(const marker::BoardEvent& event) {
    if (!event.port.empty())
        boardPort_ = event.port;
}

void HubMarkerLink::sendRequest(const marker::BoardRequest& request) {
    if (!hub_)
        throw LinkError("marker board: the hub link is not open");
    const auto status = hub_->send(rover_, msg::MarkerCommand, minorOf(request),
                                   hub::Message::bytes(marker::encodeBoardRequest(request)));
    if (status != hub::SendStatus::Queued)
        throw LinkError("The command did not reach " + rover_ + ": " + hub::toString(status));
}

void HubMarkerLink::send(const marker::BoardRequest& request) {
    try {
        sendRequest(request);
    } catch (const LinkError& error) {
        marker::BoardEvent failed;
        failed.kind = marker::BoardEvent::Kind::Result;
        failed.id = request.id;
        failed.ok = false;  // no port: it never reached the board
        failed.error = error.what();
        post(std::move(failed));
    }
}

void HubMarkerLink::apply(rosa::Led led, bool on, std::optional<int> brightness) {
    const marker::BoardRequest request = setRequest(led, on, brightness);
    sendRequest(request);
    const auto deadline = std::chrono::steady_clock::now() + timeout_;
    while (std::chrono::steady_clock::now() < deadline) {
        auto m = hub_->receive({msg::MarkerState, marker::kCommandResult, rover_}, 50ms);
        if (!m)
            continue;
        marker::BoardEvent event;
        try {
            event = marker::parseBoardEvent(m->minor, m->payloadText());
        } catch (const std::exception&) {
            continue;
        }
        noteBoardPort(event);
        if (event.id != request.id) {
            post(std::move(event));  // a queued request's result: takeNews() gets it
            continue;
        }
        if (!event.ok)
            throw LinkError(std::string("marker board refused ") + rosa::ledName(led) + ": " +
                            event.error);
        return;
    }
    throw LinkError("marker board: no answer from '" + rover_ + "' in time");
}

void HubMarkerLink::collect(LinkNews& news) {
    if (!hub_)
        return;
    hub_->clearEvents();  // before draining, so a message arriving meanwhile wakes again
    while (auto m = hub_->tryReceive({msg::MarkerState, std::nullopt, rover_})) {
        try {
            news.events.push_back(marker::parseBoardEvent(m->minor, m->payloadText()));
            noteBoardPort(news.events.back());
        } catch (const std::exception& error) {
            news.problems.push_back("A malformed state message from " + m->senderName + ": " +
                                    error.what());
        }
    }
}

}  // namespace rosa::marker_client
