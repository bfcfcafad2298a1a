#include "rosa/hub/server.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include "rosa/hub/protocol.h"
#include "rosa/hub/routing_core.h"
#include "socket_util.h"

namespace rosa::hub {

namespace {
constexpr std::size_t kReadChunk = 64 * 1024;
constexpr int kReadRounds = 8;       // chunks read from one connection per pass
constexpr int kAcceptsPerPass = 64;  // a flood of connections cannot starve the others
}  // namespace

// The poll() loop around a RoutingCore: sockets in, bytes to the core, the core's output
// out, its closed connections closed. Everything else is the core's.
class Server::Impl {
  public:
    explicit Impl(ServerOptions options)
        : options_(std::move(options)),
          clock_(options_.clock != nullptr ? *options_.clock : SteadyClock::instance()) {}

    ServerOptions options_;
    const Clock& clock_;
    std::unique_ptr<RoutingCore> core_;
    int listenFd_ = -1;
    int wakeFd_ = -1;
    std::uint16_t port_ = 0;
    std::thread thread_;
    std::atomic<bool> stopping_{false};
    mutable std::mutex mutex_;  // held by the loop while it processes; stats() reads under it
    std::set<int> open_;        // the connections' descriptors (the core's handles)
    TimePoint acceptPausedUntil_{};
    std::vector<RoutingCore::Span> spans_;

    void run();
    void acceptAll(TimePoint t);
    void readFrom(int fd, TimePoint t);
    void flush(int fd, TimePoint t);
};

void Server::Impl::run() {
    std::vector<pollfd> fds;
    while (!stopping_) {
        fds.clear();
        fds.push_back({wakeFd_, POLLIN, 0});
        {
            std::lock_guard<std::mutex> lock(mutex_);
            // A negative fd is ignored by poll(): accepts paused (out of descriptors).
            fds.push_back({clock_.now() >= acceptPausedUntil_ ? listenFd_ : -1, POLLIN, 0});
            for (int fd : open_) {
                short events = core_->wantsInput(fd) ? POLLIN : 0;
                if (core_->hasOutput(fd))
                    events |= POLLOUT;
                fds.push_back({fd, events, 0});
            }
        }
        const int ready = poll(fds.data(), fds.size(), 50);
        if (ready < 0 && errno != EINTR) {
            spdlog::error("hub: poll failed: {}", std::strerror(errno));
            break;
        }
        std::lock_guard<std::mutex> lock(mutex_);
        const TimePoint t = clock_.now();
        if (fds[0].revents & POLLIN) {
            std::uint64_t value = 0;
            (void)!::read(wakeFd_, &value, sizeof value);
        }
        if (fds[1].revents & POLLIN)
            acceptAll(t);
        for (std::size_t i = 2; i < fds.size(); ++i) {
            if (fds[i].revents & (POLLIN | POLLHUP | POLLERR))
                readFrom(fds[i].fd, t);
        }
        for (int fd : open_) {
            if (core_->hasOutput(fd))
                flush(fd, t);
        }
        core_->tick(t);
        for (int fd : core_->takeClosed(t)) {
            ::close(fd);
            open_.erase(fd);
        }
    }
}

void Server::Impl::acceptAll(TimePoint t) {
    for (int round = 0; round < kAcceptsPerPass; ++round) {
        const int fd = accept4(listenFd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            // Out of descriptors or memory: the pending connection stays in the backlog and
            // the socket stays readable, so stop polling it for a while instead of spinning.
            acceptPausedUntil_ = core_->acceptFailed(errno, t);
            return;
        }
        if (!core_->open(fd, detail::peerName(fd), t)) {
            ::close(fd);
            continue;
        }
        detail::setNoDelay(fd);
        open_.insert(fd);
    }
}

void Server::Impl::readFrom(int fd, TimePoint t) {
    std::uint8_t buffer[kReadChunk];
    for (int round = 0; round < kReadRounds && core_->wantsInput(fd); ++round) {
        const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
        if (n == 0) {
            core_->failed(fd, "closed the connection");
            return;
        }
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            core_->failed(fd, std::string("read failed: ") + std::strerror(errno));
            return;
        }
        core_->received(fd, buffer, static_cast<std::size_t>(n), t);
        if (static_cast<std::size_t>(n) < sizeof buffer)
            return;
    }
}

void Server::Impl::flush(int fd, TimePoint t) {
    while (true) {
        core_->pendingOutput(fd, spans_);
        if (spans_.empty())
            return;
        iovec iov[64];
        std::size_t count = 0;
        for (const RoutingCore::Span& span : spans_) {
            if (count == sizeof iov / sizeof iov[0])
                break;
            iov[count].iov_base = const_cast<std::uint8_t*>(span.data);
            iov[count].iov_len = span.size;
            ++count;
        }
        msghdr message{};
        message.msg_iov = iov;
        message.msg_iovlen = count;
        const ssize_t n = ::sendmsg(fd, &message, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            core_->failed(fd, std::string("write failed: ") + std::strerror(errno));
            return;
        }
        core_->written(fd, static_cast<std::size_t>(n), t);
    }
}

void validateOptions(const ServerOptions& o) {
    auto fail = [](const std::string& text) { throw std::invalid_argument("hub option " + text); };
    if (o.secret.size() < kMinSecretBytes) {
        throw std::invalid_argument("hub secret is " + std::to_string(o.secret.size()) +
                                    " bytes; at least " + std::to_string(kMinSecretBytes) +
                                    " are needed");
    }
    const std::pair<const char*, Duration> durations[] = {
        {"handshakeTimeout", o.handshakeTimeout},
        {"peerTimeout", o.peerTimeout},
        {"heartbeatInterval", o.heartbeatInterval},
        {"writeTimeout", o.writeTimeout},
        {"frameTimeout", o.frameTimeout},
        {"reclaimWindow", o.reclaimWindow},
        {"failedHandshakeRefill", o.failedHandshakeRefill},
        {"acceptPause", o.acceptPause},
        {"logWindow", o.logWindow},
    };
    for (const auto& [name, d] : durations) {
        // Checked as the hub uses it, in nanoseconds: 1e-300 s arrives here as 0.
        if (d <= Duration::zero() || d > kMaxOptionDuration) {
            fail(std::string(name) + " is " + std::to_string(d.count()) +
                 " ns; it must be more than 0 and at most 24 h");
        }
    }
    // The interval goes to clients in whole milliseconds; 0 ms would mean "none".
    if (o.heartbeatInterval < std::chrono::milliseconds(1))
        fail("heartbeatInterval is under 1 ms");
    const std::pair<const char*, std::pair<std::size_t, std::size_t>> counts[] = {
        {"reliableQueueLimit", {o.reliableQueueLimit, kMaxReliableQueueLimit}},
        {"maxConnections", {o.maxConnections, kMaxConnectionsLimit}},
        {"pingsInFlightPerOrigin", {o.pingsInFlightPerOrigin, 1u << 16}},
        {"pingsInFlightPerTarget", {o.pingsInFlightPerTarget, 1u << 20}},
        {"failedHandshakeBurst", {o.failedHandshakeBurst, 1u << 20}},
        {"logBurst", {o.logBurst, 1u << 20}},
        {"maxPayloadBytes", {o.maxPayloadBytes, kMaxPayloadLimit}},
    };
    for (const auto& [name, value] : counts) {
        if (value.first == 0 || value.first > value.second) {
            fail(std::string(name) + " is " + std::to_string(value.first) + "; it must be 1.." +
                 std::to_string(value.second));
        }
    }
    // A receiver must be able to hold one largest message, and the largest module list
    // (every connection with the most services it may declare).
    const std::size_t largestList =
        o.maxConnections * wire::kMaxModuleListEntryBytes + wire::kHeaderBytes + 6;
    const std::size_t minReceiver =
        std::max<std::size_t>(std::size_t{o.maxPayloadBytes} + 1024 + 96, largestList);
    if (o.receiverByteLimit < minReceiver) {
        fail("receiverByteLimit is " + std::to_string(o.receiverByteLimit) +
             " bytes; it must hold one largest message and the largest module list (" +
             std::to_string(minReceiver) + " bytes)");
    }
    if (o.memoryBudget < o.receiverByteLimit) {
        fail("memoryBudget is " + std::to_string(o.memoryBudget) +
             " bytes; it must be at least receiverByteLimit (" +
             std::to_string(o.receiverByteLimit) + ")");
    }
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
    validateOptions(impl_->options_);
}

Server::~Server() {
    stop();
}

void Server::start() {
    if (impl_->thread_.joinable())
        return;
    impl_->listenFd_ = detail::listenTcp(impl_->options_.listen);
    impl_->port_ = detail::boundPort(impl_->listenFd_);
    impl_->wakeFd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    impl_->core_ = std::make_unique<RoutingCore>(impl_->options_, impl_->clock_.now());
    impl_->core_->setPort(impl_->port_);
    impl_->acceptPausedUntil_ = TimePoint{};
    impl_->stopping_ = false;
    spdlog::info("hub: listening on {}:{}", impl_->options_.listen.host, impl_->port_);
    impl_->thread_ = std::thread([this] { impl_->run(); });
}

void Server::stop() {
    if (!impl_->thread_.joinable())
        return;
    impl_->stopping_ = true;
    const std::uint64_t one = 1;
    (void)!::write(impl_->wakeFd_, &one, sizeof one);
    impl_->thread_.join();
    // The core forgets every connection; its counters stay for stats() after stop().
    for (int fd : impl_->open_)
        impl_->core_->failed(fd, "the hub stopped");
    for (int fd : impl_->core_->takeClosed(impl_->clock_.now()))
        ::close(fd);
    impl_->open_.clear();
    detail::closeFd(impl_->listenFd_);
    detail::closeFd(impl_->wakeFd_);
    spdlog::info("hub: stopped");
}

std::uint16_t Server::port() const {
    return impl_->port_;
}

nlohmann::json Server::stats() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    if (!impl_->core_)
        return {{"port", impl_->port_}, {"connections", 0}, {"modules", 0}};
    return impl_->core_->stats(impl_->clock_.now());
}

std::string readSecretFile(const std::string& path) {
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0) {
        throw std::runtime_error("secret file " + path + ": " + std::strerror(errno));
    }
    if (!S_ISREG(info.st_mode))
        throw std::runtime_error("secret file " + path + " is not a file");
    if ((info.st_mode & (S_IRWXO | S_IWGRP)) != 0) {
        std::ostringstream mode;
        mode << std::oct << (info.st_mode & 0777);
        throw std::runtime_error("secret file " + path + " has mode " + mode.str() +
                                 ": others may read or write it (run: chmod 600 " + path + ")");
    }
    std::ifstream in(path, std::ios::binary);
    std::string secret((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof())
        throw std::runtime_error("cannot read secret file " + path);
    if (!secret.empty() && secret.back() == '\n')
        secret.pop_back();
    if (!secret.empty() && secret.back() == '\r')
        secret.pop_back();
    if (secret.size() < kMinSecretBytes) {
        throw std::runtime_error("secret file " + path + " holds " + std::to_string(secret.size()) +
                                 " bytes; at least " + std::to_string(kMinSecretBytes) +
                                 " are needed (e.g. head -c 32 /dev/urandom | base64 > FILE)");
    }
    return secret;
}

}  // namespace rosa::hub
