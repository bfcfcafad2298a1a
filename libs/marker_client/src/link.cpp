#include "rosa/marker_client/link.h"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "rosa/marker/protocol.h"

namespace rosa::marker_client {

namespace {

constexpr std::size_t kQueueLimit = 1024;

// A command's bytes and its reply's, as the protocol encodes them.
std::uint64_t ledCommandBytes(const marker::Command& command, rosa::Led led) {
    return encodeCommand(command).size() +
           marker::encodeReply(marker::LedReply{led, marker::LedState{true, 255}}).size();
}

}  // namespace

MarkerLink::MarkerLink()
    : wakeFd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)), epollFd_(::epoll_create1(EPOLL_CLOEXEC)) {
    if (wakeFd_ < 0 || epollFd_ < 0) {
        const std::string why = std::strerror(errno);
        ::close(wakeFd_);
        ::close(epollFd_);
        throw LinkError("marker link: no event descriptor: " + why);
    }
    watchFd(wakeFd_);
}

MarkerLink::~MarkerLink() {
    ::close(epollFd_);
    ::close(wakeFd_);
}

void MarkerLink::watchFd(int fd) {
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.fd = fd;
    if (::epoll_ctl(epollFd_, EPOLL_CTL_ADD, fd, &event) != 0 && errno != EEXIST)
        throw LinkError(std::string("marker link: cannot watch a descriptor: ") +
                        std::strerror(errno));
}

void MarkerLink::unwatchFd(int fd) {
    ::epoll_ctl(epollFd_, EPOLL_CTL_DEL, fd, nullptr);
}

void MarkerLink::allOff() {
    for (rosa::Led led : rosa::kAllLeds)
        setLed(led, false, -1);
}

void MarkerLink::count(const marker::BoardRequest& request) {
    if (request.kind == marker::BoardRequest::Kind::Query) {
        lineBytes_ += marker::encodeCommand(marker::QueryStatus{}).size() +
                      marker::encodeReply(marker::StatusReply{}).size();
        ++boardCommands_;
        return;
    }
    if (request.brightness) {
        lineBytes_ +=
            ledCommandBytes(marker::SetBrightness{request.led, *request.brightness}, request.led);
        ++boardCommands_;
    }
    if (request.on) {
        lineBytes_ += *request.on ? ledCommandBytes(marker::TurnOn{request.led}, request.led)
                                  : ledCommandBytes(marker::TurnOff{request.led}, request.led);
        ++boardCommands_;
    }
}

void MarkerLink::setLed(rosa::Led led, bool on, int brightness) {
    if (brightness > marker::kMaxBrightness)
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
    marker::BoardRequest done;
    done.kind = marker::BoardRequest::Kind::Set;
    done.led = led;
    done.on = on;
    done.brightness = level;
    count(done);
    if (level)
        known.brightness = level;
    known.on = on;
}

marker::BoardRequest MarkerLink::setRequest(rosa::Led led, bool on, std::optional<int> brightness) {
    marker::BoardRequest request;
    request.kind = marker::BoardRequest::Kind::Set;
    request.id = nextRequestId();
    request.led = led;
    request.on = on;
    request.brightness = brightness;
    return request;
}

std::uint64_t MarkerLink::submit(marker::BoardRequest request) {
    request.id = nextRequestId();
    if (request.kind == marker::BoardRequest::Kind::Set)
        known_[static_cast<std::size_t>(request.led)] = {};
    count(request);
    send(request);
    return request.id;
}

void MarkerLink::send(const marker::BoardRequest& request) {
    marker::BoardEvent refused;
    refused.kind = marker::BoardEvent::Kind::Result;
    refused.id = request.id;
    refused.ok = false;
    refused.error = "this marker link carries out blocking commands only";
    post(std::move(refused));
}

void MarkerLink::collect(LinkNews& /*news*/) {}

void MarkerLink::post(marker::BoardEvent event) {
    {
        std::lock_guard lock(mutex_);
        queue_.push_back(std::move(event));
        // Nobody taking the news (blocking use only): the oldest go.
        while (queue_.size() > kQueueLimit)
            queue_.pop_front();
    }
    posted_.notify_all();
    const std::uint64_t one = 1;
    // Only fails when the counter is saturated, which leaves it readable anyway.
    [[maybe_unused]] const auto written = ::write(wakeFd_, &one, sizeof one);
}

LinkNews MarkerLink::takeNews() {
    std::uint64_t count = 0;
    [[maybe_unused]] const auto read = ::read(wakeFd_, &count, sizeof count);  // clears it
    LinkNews news;
    {
        std::lock_guard lock(mutex_);
        news.events.assign(std::make_move_iterator(queue_.begin()),
                           std::make_move_iterator(queue_.end()));
        queue_.clear();
    }
    collect(news);
    return news;
}

std::optional<marker::BoardEvent> MarkerLink::awaitResult(std::uint64_t id, Duration timeout) {
    std::unique_lock lock(mutex_);
    std::optional<marker::BoardEvent> result;
    posted_.wait_for(lock, timeout, [&] {
        for (auto it = queue_.begin(); it != queue_.end(); ++it) {
            if (it->kind == marker::BoardEvent::Kind::Result && it->id == id) {
                result = std::move(*it);
                queue_.erase(it);
                return true;
            }
        }
        return false;
    });
    return result;
}

}  // namespace rosa::marker_client
