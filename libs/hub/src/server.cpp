#include "rosa/hub/server.h"

#include <malloc.h>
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
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>
#include <unordered_map>

#include "rosa/hub/protocol.h"
#include "socket_util.h"

namespace rosa::hub {

using namespace wire;

namespace {

using Bytes = std::vector<std::uint8_t>;
using Shared = std::shared_ptr<const Bytes>;
// Latest-only slots are per (major, minor, sender).
using LatestKey = std::tuple<std::uint16_t, std::uint16_t, ModuleId>;

constexpr std::size_t kReadChunk = 64 * 1024;
constexpr std::size_t kMaxControlQueue = 4096;
constexpr std::size_t kReadPauseControl = 1024;
constexpr std::size_t kMaxSubscriptions = 256;
constexpr std::size_t kMaxServices = 256;
// Charged per queued frame on top of its bytes (the shared pointer, the queue or map
// node), so that a flood of tiny frames meets the byte limit too.
constexpr std::size_t kFrameOverhead = 96;
// Freed queue memory is handed back to the system (malloc_trim) once this much is free.
constexpr std::size_t kTrimAfterBytes = 4u << 20;
constexpr std::size_t kMaxTrackedAddresses = 16384;

Shared share(Bytes bytes) {
    return std::make_shared<const Bytes>(std::move(bytes));
}

bool subscriptionMatches(const Subscription& s, const Message& m) {
    return s.major == m.major && (!s.minor || *s.minor == m.minor) &&
           (s.sender.empty() || s.sender == m.senderName);
}

struct Connection {
    enum class State { Handshake, Authenticated, Registered };
    int fd = -1;
    std::string peer;
    State state = State::Handshake;
    HubHandshake handshake;
    FrameDecoder decoder{kHandshakeMaxBody};
    TimePoint acceptedAt{}, lastHeard{}, lastSent{}, lastWriteProgress{};
    bool dead = false;
    bool closeAfterFlush = false;
    std::string deathReason;

    ModuleId id = kNoModule;
    std::string name;
    Token token{};
    std::vector<Subscription> subscriptions;
    std::vector<Service> services;

    std::deque<Shared> control;   // handshake, replies, pings: sent first
    std::deque<Shared> reliable;  // bounded by reliableQueueLimit
    std::map<LatestKey, Shared> latest;
    std::deque<LatestKey> latestOrder;  // the keys of `latest`, oldest first
    // Frames taken from the queues, written with one writev(); `offset` into the first.
    std::deque<Shared> inflight;
    std::size_t offset = 0;
    // Bytes (plus kFrameOverhead each) of every frame in every queue above, inflight too:
    // held under ServerOptions::receiverByteLimit.
    std::size_t chargedBytes = 0;
    // Pings forwarded to this module, per origin ID, not yet answered (when forwarded).
    std::map<ModuleId, std::deque<TimePoint>> pingsOwed;
    std::size_t pingsOwedTotal = 0;

    std::uint64_t messagesIn = 0, messagesOut = 0, bytesOut = 0;
    std::uint64_t droppedLatest = 0, rejectedFull = 0, droppedReliablePublish = 0, pingsBusy = 0;
    std::uint64_t lastMessagesIn = 0, lastMessagesOut = 0;
    double rateIn = 0, rateOut = 0;

    Connection(std::string secret, Nonce nonce) : handshake(std::move(secret), nonce) {}

    bool hasOutput() const {
        return !inflight.empty() || !control.empty() || !reliable.empty() || !latest.empty();
    }
    std::size_t pendingBytes() const {
        std::size_t n = 0;
        for (const auto& f : inflight)
            n += f->size();
        n -= offset;
        for (const auto& f : control)
            n += f->size();
        for (const auto& f : reliable)
            n += f->size();
        for (const auto& [key, f] : latest)
            n += f->size();
        return n;
    }
};

struct Reservation {
    std::string name;
    Token token{};
    TimePoint expires{};
};

// A token bucket of failed handshakes for one address.
struct AddressBudget {
    double tokens = 0;
    TimePoint updated{};
};

// At most `burst` lines per kind per window; the rest are counted and summed up in one
// line when the window ends, so a flood cannot fill the disk through the log.
class LogLimiter {
  public:
    LogLimiter(std::size_t burst, Duration window) : burst_(burst), window_(window) {}
    bool allow(const char* kind, TimePoint t) {
        Window& w = windows_[kind];
        roll(kind, w, t);
        if (w.lines < burst_) {
            ++w.lines;
            return true;
        }
        ++w.suppressed;
        ++suppressedTotal_;
        return false;
    }
    // Writes the summaries of windows that ended.
    void flush(TimePoint t) {
        for (auto& [kind, w] : windows_)
            roll(kind, w, t);
    }
    std::uint64_t suppressedTotal() const { return suppressedTotal_; }

  private:
    struct Window {
        TimePoint start{};
        std::size_t lines = 0;
        std::uint64_t suppressed = 0;
        bool started = false;
    };
    void roll(const std::string& kind, Window& w, TimePoint t) {
        if (w.started && t - w.start < window_)
            return;
        if (w.suppressed > 0) {
            spdlog::warn("hub: {} more '{}' log lines suppressed in {:.0f} s", w.suppressed, kind,
                         toSeconds(t - w.start));
        }
        w = Window{t, 0, 0, true};
    }
    std::size_t burst_;
    Duration window_;
    std::map<std::string, Window> windows_;
    std::uint64_t suppressedTotal_ = 0;
};

std::string addressOf(const std::string& peer) {
    const auto colon = peer.rfind(':');
    return colon == std::string::npos ? peer : peer.substr(0, colon);
}

}  // namespace

class Server::Impl {
  public:
    explicit Impl(ServerOptions options)
        : options_(std::move(options)),
          clock_(options_.clock != nullptr ? *options_.clock : SteadyClock::instance()),
          log_(options_.logBurst, options_.logWindow) {}

    ServerOptions options_;
    const Clock& clock_;
    LogLimiter log_;
    int listenFd_ = -1;
    int wakeFd_ = -1;
    std::uint16_t port_ = 0;
    std::thread thread_;
    std::atomic<bool> stopping_{false};
    mutable std::mutex mutex_;  // held by the loop while it processes; stats() reads under it

    std::map<int, std::unique_ptr<Connection>> connections_;
    std::unordered_map<ModuleId, Connection*> byId_;
    std::unordered_map<std::string, Connection*> byName_;
    std::map<ModuleId, Reservation> reservations_;
    ModuleId nextId_ = 1;
    TimePoint startedAt_{}, lastTick_{}, lastHeartbeat_{};

    std::uint64_t messagesIn_ = 0, messagesOut_ = 0, bytesOut_ = 0, droppedLatest_ = 0,
                  rejectedFull_ = 0, droppedReliablePublish_ = 0, noSuchTarget_ = 0;
    std::map<std::uint16_t, std::uint64_t> dropsByMajor_;
    std::uint64_t refusedAuth_ = 0, refusedName_ = 0, protocolErrors_ = 0, handshakeTimeouts_ = 0,
                  silentDropped_ = 0, stalledDropped_ = 0, accepted_ = 0;
    std::uint64_t refusedConnectionCap_ = 0, refusedRateLimited_ = 0, acceptErrors_ = 0,
                  pingsBusy_ = 0, droppedOverByteLimit_ = 0, trims_ = 0;
    std::unordered_map<std::string, AddressBudget> budgets_;
    TimePoint acceptPausedUntil_{};
    std::size_t freedSinceTrim_ = 0;

    TimePoint now() const { return clock_.now(); }
    // Lines below the log level are neither written nor counted.
    bool logAllowed(const char* kind, spdlog::level::level_enum level, TimePoint t) {
        return spdlog::should_log(level) && log_.allow(kind, t);
    }

    void charge(Connection& c, const Shared& f) { c.chargedBytes += f->size() + kFrameOverhead; }
    void release(Connection& c, const Shared& f) {
        const std::size_t n = f->size() + kFrameOverhead;
        c.chargedBytes -= std::min(c.chargedBytes, n);
        freedSinceTrim_ += n;
    }
    bool fits(const Connection& c, std::size_t bytes) const {
        return c.chargedBytes + bytes + kFrameOverhead <= options_.receiverByteLimit;
    }
    // Drops the oldest latest-only frames of `c` until `bytes` more fit (they are the ones
    // a receiver may lose); false if they do not fit even then.
    bool makeRoom(Connection& c, std::size_t bytes, std::uint16_t major) {
        while (!fits(c, bytes) && !c.latestOrder.empty()) {
            auto it = c.latest.find(c.latestOrder.front());
            c.latestOrder.pop_front();
            release(c, it->second);
            c.latest.erase(it);
            ++c.droppedLatest;
            ++droppedLatest_;
            ++droppedOverByteLimit_;
            ++dropsByMajor_[major];
        }
        return fits(c, bytes);
    }
    // The failed-handshake budget of `address` now (refilled for the time since).
    AddressBudget* budgetOf(const std::string& address, TimePoint t) {
        auto it = budgets_.find(address);
        if (it == budgets_.end()) {
            if (budgets_.size() >= kMaxTrackedAddresses)
                return nullptr;
            it = budgets_
                     .emplace(address, AddressBudget{static_cast<double>(
                                                         options_.failedHandshakeBurst),
                                                     t})
                     .first;
        }
        AddressBudget& b = it->second;
        const double refill = options_.failedHandshakeRefill.count() > 0
                                  ? toSeconds(t - b.updated) /
                                        toSeconds(options_.failedHandshakeRefill)
                                  : static_cast<double>(options_.failedHandshakeBurst);
        b.tokens =
            std::min(static_cast<double>(options_.failedHandshakeBurst), b.tokens + refill);
        b.updated = t;
        return &b;
    }
    void forwardPing(Connection& origin, PingBody ping, TimePoint t);
    void forwardPong(Connection& target, const PongBody& pong, TimePoint t);

    void run();
    void acceptAll(TimePoint t);
    void readFrom(Connection& c, TimePoint t);
    void decodeFrames(Connection& c, TimePoint t);
    void refuseProtocol(Connection& c, const ProtocolError& e, TimePoint t);
    // A module with this many answers waiting is not read from until it takes them: a
    // flood of requests slows its sender down instead of filling the hub.
    static bool readPaused(const Connection& c) { return c.control.size() >= kReadPauseControl; }
    void handleFrame(Connection& c, Frame& frame, TimePoint t);
    void handleRegister(Connection& c, const RegisterBody& body);
    void handleMessage(Connection& c, MessageBody body);
    void flush(Connection& c, TimePoint t);
    void timers(TimePoint t);
    void drop(Connection& c, const std::string& reason);
    void removeDead();

    // Control frames are the hub's answers to `c`'s own requests and pings forwarded to
    // it (bounded per origin), so a module that fills this is not reading its replies.
    void sendControl(Connection& c, Bytes frame, TimePoint t) {
        if (!c.hasOutput())
            c.lastWriteProgress = t;
        if (c.control.size() >= kMaxControlQueue || !makeRoom(c, frame.size(), 0)) {
            drop(c, "not reading the hub's replies (control queue full)");
            return;
        }
        c.control.push_back(share(std::move(frame)));
        charge(c, c.control.back());
    }
    // Queues a module message for `c`; false when its reliable queue is full.
    bool deliver(Connection& c, const Shared& frame, const Message& m, TimePoint t) {
        if (!c.hasOutput())
            c.lastWriteProgress = t;
        if (m.delivery == Delivery::LatestOnly) {
            const LatestKey key{m.major, m.minor, m.senderId};
            auto countDrop = [&] {
                ++c.droppedLatest;
                ++droppedLatest_;
                ++dropsByMajor_[m.major];
            };
            auto it = c.latest.find(key);
            if (it != c.latest.end()) {
                countDrop();
                // The older one is never sent; the newer one takes its place in the order
                // if it fits in the byte limit, else the older one stays.
                if (c.chargedBytes - std::min(c.chargedBytes, it->second->size()) +
                        frame->size() <=
                    options_.receiverByteLimit) {
                    release(c, it->second);
                    it->second = frame;
                    charge(c, frame);
                } else {
                    ++droppedOverByteLimit_;
                }
                return true;
            }
            if (!fits(c, frame->size())) {
                countDrop();
                ++droppedOverByteLimit_;
                return true;
            }
            c.latest.emplace(key, frame);
            c.latestOrder.push_back(key);
            charge(c, frame);
            return true;
        }
        if (c.reliable.size() >= options_.reliableQueueLimit || !makeRoom(c, frame->size(), m.major))
            return false;
        c.reliable.push_back(frame);
        charge(c, frame);
        return true;
    }
    Connection* findLive(ModuleId id, const std::string& name) {
        if (id != kNoModule) {
            auto it = byId_.find(id);
            return it == byId_.end() || it->second->dead ? nullptr : it->second;
        }
        auto it = byName_.find(name);
        return it == byName_.end() || it->second->dead ? nullptr : it->second;
    }
    nlohmann::json statsLocked() const;
};

void Server::Impl::run() {
    std::vector<pollfd> fds;
    std::vector<Connection*> order;
    while (!stopping_) {
        fds.clear();
        order.clear();
        fds.push_back({wakeFd_, POLLIN, 0});
        {
            std::lock_guard<std::mutex> lock(mutex_);
            // A negative fd is ignored by poll(): accepts paused.
            fds.push_back({now() >= acceptPausedUntil_ ? listenFd_ : -1, POLLIN, 0});
            for (auto& [fd, c] : connections_) {
                short events = c->closeAfterFlush || readPaused(*c) ? 0 : POLLIN;
                if (c->hasOutput())
                    events |= POLLOUT;
                fds.push_back({fd, events, 0});
                order.push_back(c.get());
            }
        }
        const int ready = poll(fds.data(), fds.size(), 50);
        if (ready < 0 && errno != EINTR) {
            spdlog::error("hub: poll failed: {}", std::strerror(errno));
            break;
        }
        std::lock_guard<std::mutex> lock(mutex_);
        const TimePoint t = now();
        if (fds[0].revents & POLLIN) {
            std::uint64_t value = 0;
            (void)!::read(wakeFd_, &value, sizeof value);
        }
        if (fds[1].revents & POLLIN)
            acceptAll(t);
        for (std::size_t i = 0; i < order.size(); ++i) {
            Connection& c = *order[i];
            const short revents = fds[i + 2].revents;
            if (c.dead)
                continue;
            if (revents & (POLLIN | POLLHUP | POLLERR))
                readFrom(c, t);
        }
        for (auto& [fd, c] : connections_) {
            if (!c->dead && c->hasOutput())
                flush(*c, t);
            // Frames held back while its answers waited, now that they were taken.
            if (!c->dead && !readPaused(*c) && c->decoder.buffered() > 0)
                decodeFrames(*c, t);
            if (!c->dead && c->closeAfterFlush && !c->hasOutput())
                c->dead = true;
        }
        timers(t);
        removeDead();
    }
}

void Server::Impl::acceptAll(TimePoint t) {
    // A bounded number per round: a flood of connections cannot starve the others.
    for (int round = 0; round < 64; ++round) {
        const int fd = accept4(listenFd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            // Out of descriptors or memory: the pending connection stays in the backlog and
            // the socket stays readable, so stop polling it for a while instead of spinning.
            ++acceptErrors_;
            acceptPausedUntil_ = t + options_.acceptPause;
            if (logAllowed("accept failed", spdlog::level::warn, t)) {
                spdlog::warn("hub: accept failed: {}; pausing accepts for {:.1f} s",
                             std::strerror(errno), toSeconds(options_.acceptPause));
            }
            return;
        }
        const std::string peer = detail::peerName(fd);
        if (connections_.size() >= options_.maxConnections) {
            ::close(fd);
            ++refusedConnectionCap_;
            if (logAllowed("connection cap", spdlog::level::warn, t)) {
                spdlog::warn("hub: refused {}: {} connections are open (the limit)", peer,
                             connections_.size());
            }
            continue;
        }
        if (AddressBudget* budget = budgetOf(addressOf(peer), t);
            budget != nullptr && budget->tokens < 1) {
            ::close(fd);
            ++refusedRateLimited_;
            if (logAllowed("rate limited", spdlog::level::warn, t)) {
                spdlog::warn("hub: refused {}: too many failed handshakes from {}", peer,
                             addressOf(peer));
            }
            continue;
        }
        detail::setNoDelay(fd);
        auto c = std::make_unique<Connection>(options_.secret, randomArray<kNonceBytes>());
        c->fd = fd;
        c->peer = peer;
        c->acceptedAt = c->lastHeard = c->lastSent = c->lastWriteProgress = t;
        ++accepted_;
        if (logAllowed("connection", spdlog::level::info, t))
            spdlog::info("hub: connection from {}", c->peer);
        connections_.emplace(fd, std::move(c));
    }
}

void Server::Impl::readFrom(Connection& c, TimePoint t) {
    std::uint8_t buffer[kReadChunk];
    for (int round = 0; round < 8 && !c.dead && !readPaused(c); ++round) {
        const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, 0);
        if (n == 0) {
            drop(c, "closed the connection");
            return;
        }
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            drop(c, std::string("read failed: ") + std::strerror(errno));
            return;
        }
        c.lastHeard = t;
        try {
            c.decoder.feed(buffer, static_cast<std::size_t>(n));
        } catch (const ProtocolError& e) {
            refuseProtocol(c, e, t);
            return;
        }
        decodeFrames(c, t);
        if (static_cast<std::size_t>(n) < sizeof buffer)
            return;
    }
}

void Server::Impl::decodeFrames(Connection& c, TimePoint t) {
    try {
        while (!c.dead && !c.closeAfterFlush && !readPaused(c)) {
            auto frame = c.decoder.next();
            if (!frame)
                break;
            handleFrame(c, *frame, t);
        }
    } catch (const ProtocolError& e) {
        refuseProtocol(c, e, t);
    }
}

void Server::Impl::refuseProtocol(Connection& c, const ProtocolError& e, TimePoint t) {
    ++protocolErrors_;
    if (logAllowed("protocol error", spdlog::level::warn, t)) {
        spdlog::warn("hub: refused {}{}: protocol error: {}", c.peer,
                     c.name.empty() ? "" : " (" + c.name + ")", e.what());
    }
    drop(c, std::string("protocol error: ") + e.what());
}

void Server::Impl::handleFrame(Connection& c, Frame& frame, TimePoint t) {
    if (c.state == Connection::State::Handshake) {
        for (auto& reply : c.handshake.onFrame(frame))
            sendControl(c, std::move(reply), t);
        if (c.handshake.verdict() == HubHandshake::Verdict::Accepted) {
            c.state = Connection::State::Authenticated;
        } else if (c.handshake.verdict() == HubHandshake::Verdict::Refused) {
            ++refusedAuth_;
            if (AddressBudget* budget = budgetOf(addressOf(c.peer), t); budget != nullptr)
                budget->tokens = std::max(0.0, budget->tokens - 1);
            if (logAllowed("refused", spdlog::level::warn, t))
                spdlog::warn("hub: refused {}: {}", c.peer, c.handshake.refusal());
            c.deathReason = c.handshake.refusal();
            c.closeAfterFlush = true;
        }
        return;
    }
    if (frame.type == FrameType::Heartbeat) {
        Reader(frame.body).finish("Heartbeat");
        return;
    }
    if (frame.type == FrameType::Bye) {
        c.deathReason = "said goodbye";
        c.closeAfterFlush = true;
        return;
    }
    if (c.state == Connection::State::Authenticated) {
        if (frame.type != FrameType::Register) {
            throw ProtocolError(std::string("expected Register, got ") + toString(frame.type));
        }
        handleRegister(c, decodeRegister(frame.body));
        return;
    }
    switch (frame.type) {
        case FrameType::Message: {
            handleMessage(c, decodeMessage(frame.body));
            return;
        }
        case FrameType::Subscribe:
        case FrameType::Unsubscribe: {
            const SubscribeBody body = decodeSubscribe(frame.body);
            auto& subs = c.subscriptions;
            auto it = std::find(subs.begin(), subs.end(), body.subscription);
            if (frame.type == FrameType::Subscribe && it == subs.end()) {
                if (subs.size() >= kMaxSubscriptions) {
                    sendControl(
                        c,
                        encodeFrame(FrameType::Error,
                                    encode(ErrorBody{body.requestId, ErrorCode::TooManyRequests,
                                                     "too many subscriptions"})),
                        t);
                    return;
                }
                subs.push_back(body.subscription);
            } else if (frame.type == FrameType::Unsubscribe && it != subs.end()) {
                subs.erase(it);
            }
            sendControl(c, encodeFrame(FrameType::Ack, encode(AckBody{body.requestId})), t);
            return;
        }
        case FrameType::DeclareServices: {
            ServicesBody body = decodeServices(frame.body);
            if (body.services.size() > kMaxServices) {
                throw ProtocolError("more than 256 services declared");
            }
            c.services = std::move(body.services);
            sendControl(c, encodeFrame(FrameType::Ack, encode(AckBody{body.requestId})), t);
            return;
        }
        case FrameType::ListModules: {
            const AckBody request = decodeAck(frame.body);
            ModuleListBody list{request.requestId, {}};
            for (const auto& [id, other] : byId_) {
                if (other->dead)
                    continue;
                list.modules.push_back(ModuleInfo{id, other->name, other->services});
            }
            std::sort(list.modules.begin(), list.modules.end(),
                      [](const ModuleInfo& a, const ModuleInfo& b) { return a.id < b.id; });
            sendControl(c, encodeFrame(FrameType::ModuleList, encode(list)), t);
            return;
        }
        case FrameType::StatsRequest: {
            const AckBody request = decodeAck(frame.body);
            sendControl(
                c,
                encodeFrame(FrameType::StatsReply,
                            encode(StatsReplyBody{request.requestId, statsLocked().dump()})),
                t);
            return;
        }
        case FrameType::Ping: {
            PingBody ping = decodePing(frame.body);
            if (ping.target.empty()) {
                sendControl(c,
                            encodeFrame(FrameType::Pong,
                                        encode(PongBody{ping.requestId, c.id, PingStatus::Ok})),
                            t);
                return;
            }
            Connection* target = findLive(kNoModule, ping.target);
            if (target == nullptr) {
                sendControl(
                    c,
                    encodeFrame(FrameType::Pong,
                                encode(PongBody{ping.requestId, c.id, PingStatus::NoSuchTarget})),
                    t);
                return;
            }
            ping.originId = c.id;
            forwardPing(*target, ping, t);
            return;
        }
        case FrameType::Pong: {
            forwardPong(c, decodePong(frame.body), t);
            return;
        }
        default:
            throw ProtocolError(std::string("a module may not send ") + toString(frame.type));
    }
}

// A ping is forwarded only while the target owes this origin fewer than
// pingsInFlightPerOrigin answers, so a flood of pings fills no one's queue but the
// pinger's own (with Busy answers it must read).
void Server::Impl::forwardPing(Connection& target, PingBody ping, TimePoint t) {
    auto expire = [&](std::deque<TimePoint>& owed) {
        while (!owed.empty() && t - owed.front() > options_.peerTimeout) {
            owed.pop_front();
            --target.pingsOwedTotal;
        }
    };
    if (target.pingsOwedTotal >= options_.pingsInFlightPerTarget) {
        for (auto it = target.pingsOwed.begin(); it != target.pingsOwed.end();) {
            expire(it->second);
            it = it->second.empty() ? target.pingsOwed.erase(it) : std::next(it);
        }
    }
    std::deque<TimePoint>& owed = target.pingsOwed[ping.originId];
    expire(owed);
    Connection* origin = findLive(ping.originId, "");
    if (owed.size() >= options_.pingsInFlightPerOrigin ||
        target.pingsOwedTotal >= options_.pingsInFlightPerTarget) {
        ++target.pingsBusy;
        ++pingsBusy_;
        if (origin != nullptr) {
            sendControl(*origin,
                        encodeFrame(FrameType::Pong, encode(PongBody{ping.requestId, ping.originId,
                                                                     PingStatus::Busy})),
                        t);
        }
        return;
    }
    owed.push_back(t);
    ++target.pingsOwedTotal;
    sendControl(target, encodeFrame(FrameType::Ping, encode(ping)), t);
}

// Only a Pong the hub asked for (a forwarded Ping) goes on: a module cannot fill another's
// queue with Pongs it never asked for.
void Server::Impl::forwardPong(Connection& target, const PongBody& pong, TimePoint t) {
    auto it = target.pingsOwed.find(pong.originId);
    if (it == target.pingsOwed.end() || it->second.empty())
        return;
    it->second.pop_front();
    --target.pingsOwedTotal;
    if (it->second.empty())
        target.pingsOwed.erase(it);
    if (Connection* origin = findLive(pong.originId, ""); origin != nullptr)
        sendControl(*origin, encodeFrame(FrameType::Pong, encode(pong)), t);
}

void Server::Impl::handleRegister(Connection& c, const RegisterBody& body) {
    const TimePoint t = now();
    auto refuse = [&](ErrorCode code, const std::string& text) {
        sendControl(c, encodeFrame(FrameType::Error, encode(ErrorBody{body.requestId, code, text})),
                    t);
        c.deathReason = text;
        c.closeAfterFlush = true;
    };
    if (!isValidModuleName(body.name)) {
        refuse(ErrorCode::BadName,
               "module name '" + body.name + "' is not 1..64 characters of A-Z a-z 0-9 _ . -");
        return;
    }
    const bool hasToken = body.token != Token{};
    // A live module holding the name keeps it unless the newcomer shows its token (the same
    // module coming back before the hub noticed the old link die).
    if (Connection* holder = findLive(kNoModule, body.name); holder != nullptr) {
        if (!hasToken || body.token != holder->token || body.reclaimId != holder->id) {
            ++refusedName_;
            if (logAllowed("refused", spdlog::level::warn, t))
                spdlog::warn("hub: refused {}: name '{}' is held by live module {}", c.peer, body.name,
                         holder->id);
            refuse(ErrorCode::NameTaken, "the name '" + body.name + "' is held by a live module");
            return;
        }
        spdlog::info("hub: module '{}' ({}) came back from {}; closing its old link", body.name,
                     holder->id, c.peer);
        drop(*holder, "replaced by a reconnect with its token");
    }
    ModuleId id = kNoModule;
    Token token{};
    bool reclaimed = false;
    if (body.reclaimId != kNoModule && hasToken) {
        auto reservation = reservations_.find(body.reclaimId);
        const bool idLive = findLive(body.reclaimId, "") != nullptr;
        if (reservation != reservations_.end()) {
            if (reservation->second.token == body.token) {
                id = body.reclaimId;
                token = body.token;
                reclaimed = true;
                reservations_.erase(reservation);
            }
        } else if (!idLive) {
            // Unknown to this hub (it restarted): adopt the ID and token the module held.
            id = body.reclaimId;
            token = body.token;
            reclaimed = true;
        }
    }
    if (id == kNoModule) {
        while (byId_.count(nextId_) != 0 || reservations_.count(nextId_) != 0)
            ++nextId_;
        id = nextId_++;
        token = randomArray<kTokenBytes>();
    }
    nextId_ = std::max(nextId_, id + 1);
    c.id = id;
    c.name = body.name;
    c.token = token;
    c.state = Connection::State::Registered;
    c.decoder.setMaxBody(options_.maxPayloadBytes + 1024);
    byId_[id] = &c;
    byName_[c.name] = &c;
    const auto heartbeatMs = static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(options_.heartbeatInterval).count());
    sendControl(c,
                encodeFrame(FrameType::Registered,
                            encode(RegisteredBody{body.requestId, id, token, heartbeatMs})),
                t);
    if (logAllowed("module", spdlog::level::info, t)) {
        spdlog::info("hub: registered '{}' as ID {} from {}{}", c.name, id, c.peer,
                     reclaimed ? " (ID reclaimed)" : "");
    }
}

void Server::Impl::handleMessage(Connection& c, MessageBody body) {
    const TimePoint t = now();
    Message& m = body.message;
    m.senderId = c.id;
    m.senderName = c.name;
    ++c.messagesIn;
    ++messagesIn_;
    if (m.payload.size() > options_.maxPayloadBytes) {
        throw ProtocolError("payload over the size limit");
    }
    if (m.routing == Routing::Unicast) {
        Connection* target = findLive(m.targetId, m.targetName);
        SendResultBody result{body.requestId, SendStatus::NoSuchTarget, kNoModule};
        if (target == nullptr) {
            ++noSuchTarget_;
        } else {
            m.targetId = target->id;
            m.targetName = target->name;
            const Shared frame = share(encodeFrame(FrameType::Message, encode(MessageBody{0, m})));
            result.targetId = target->id;
            if (deliver(*target, frame, m, t)) {
                result.status = SendStatus::Queued;
            } else {
                result.status = SendStatus::QueueFull;
                ++target->rejectedFull;
                ++rejectedFull_;
                ++dropsByMajor_[m.major];
            }
        }
        if (body.requestId != 0) {
            sendControl(c, encodeFrame(FrameType::SendResult, encode(result)), t);
        }
        return;
    }
    m.targetId = kNoModule;
    m.targetName.clear();
    const Shared frame = share(encodeFrame(FrameType::Message, encode(MessageBody{0, m})));
    for (const auto& [id, other] : byId_) {
        if (other == &c || other->dead)
            continue;
        if (m.routing == Routing::Publish &&
            std::none_of(other->subscriptions.begin(), other->subscriptions.end(),
                         [&](const Subscription& s) { return subscriptionMatches(s, m); })) {
            continue;
        }
        if (!deliver(*other, frame, m, t)) {
            ++other->droppedReliablePublish;
            ++droppedReliablePublish_;
            ++dropsByMajor_[m.major];
        }
    }
}

void Server::Impl::flush(Connection& c, TimePoint t) {
    constexpr std::size_t kMaxBatch = 64;
    constexpr std::size_t kMaxBatchBytes = 256 * 1024;
    while (!c.dead) {
        // Top up the batch in priority order: control, then reliable, then latest-only.
        std::size_t batchBytes = 0;
        for (const auto& f : c.inflight)
            batchBytes += f->size();
        while (c.inflight.size() < kMaxBatch && batchBytes < kMaxBatchBytes) {
            Shared next;
            if (!c.control.empty()) {
                next = std::move(c.control.front());
                c.control.pop_front();
            } else if (!c.reliable.empty()) {
                next = std::move(c.reliable.front());
                c.reliable.pop_front();
            } else if (!c.latestOrder.empty()) {
                const LatestKey key = c.latestOrder.front();
                c.latestOrder.pop_front();
                auto it = c.latest.find(key);
                next = std::move(it->second);
                c.latest.erase(it);
            } else {
                break;
            }
            batchBytes += next->size();
            c.inflight.push_back(std::move(next));
        }
        if (c.inflight.empty())
            return;
        iovec iov[kMaxBatch];
        int count = 0;
        for (const auto& f : c.inflight) {
            const std::size_t skip = count == 0 ? c.offset : 0;
            iov[count].iov_base = const_cast<std::uint8_t*>(f->data() + skip);
            iov[count].iov_len = f->size() - skip;
            ++count;
        }
        msghdr message{};
        message.msg_iov = iov;
        message.msg_iovlen = static_cast<std::size_t>(count);
        const ssize_t n = ::sendmsg(c.fd, &message, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            drop(c, std::string("write failed: ") + std::strerror(errno));
            return;
        }
        c.bytesOut += static_cast<std::size_t>(n);
        bytesOut_ += static_cast<std::size_t>(n);
        c.lastWriteProgress = c.lastSent = t;
        std::size_t left = static_cast<std::size_t>(n);
        while (left > 0) {
            const std::size_t rest = c.inflight.front()->size() - c.offset;
            if (left < rest) {
                c.offset += left;
                break;
            }
            left -= rest;
            c.offset = 0;
            release(c, c.inflight.front());
            c.inflight.pop_front();
            ++c.messagesOut;
            ++messagesOut_;
        }
    }
}

void Server::Impl::timers(TimePoint t) {
    for (auto& [fd, cp] : connections_) {
        Connection& c = *cp;
        if (c.dead)
            continue;
        if (c.state != Connection::State::Registered) {
            if (t - c.acceptedAt > options_.handshakeTimeout) {
                ++handshakeTimeouts_;
                if (logAllowed("handshake deadline", spdlog::level::warn, t))
                    spdlog::warn("hub: refused {}: no registration within the handshake deadline",
                             c.peer);
                drop(c, "handshake deadline passed");
            }
            continue;
        }
        if (t - c.lastHeard > options_.peerTimeout) {
            ++silentDropped_;
            if (logAllowed("module", spdlog::level::warn, t))
                spdlog::warn("hub: dropping '{}' ({}): silent for {:.1f} s", c.name, c.id,
                         toSeconds(t - c.lastHeard));
            drop(c, "silent peer");
        } else if (c.hasOutput() && t - c.lastWriteProgress > options_.writeTimeout) {
            ++stalledDropped_;
            if (logAllowed("module", spdlog::level::warn, t))
                spdlog::warn("hub: dropping '{}' ({}): {} bytes waiting, none read for {:.1f} s",
                         c.name, c.id, c.pendingBytes(), toSeconds(t - c.lastWriteProgress));
            drop(c, "stalled receiver");
        }
    }
    if (t - lastHeartbeat_ >= options_.heartbeatInterval / 2) {
        lastHeartbeat_ = t;
        for (auto& [fd, cp] : connections_) {
            Connection& c = *cp;
            if (!c.dead && c.state == Connection::State::Registered && !c.hasOutput() &&
                t - c.lastSent >= options_.heartbeatInterval) {
                sendControl(c, encodeFrame(FrameType::Heartbeat, {}), t);
                flush(c, t);
            }
        }
    }
    if (t - lastTick_ >= std::chrono::seconds(1)) {
        const double seconds = toSeconds(t - lastTick_);
        lastTick_ = t;
        for (auto& [fd, cp] : connections_) {
            Connection& c = *cp;
            c.rateIn = static_cast<double>(c.messagesIn - c.lastMessagesIn) / seconds;
            c.rateOut = static_cast<double>(c.messagesOut - c.lastMessagesOut) / seconds;
            c.lastMessagesIn = c.messagesIn;
            c.lastMessagesOut = c.messagesOut;
        }
        for (auto it = reservations_.begin(); it != reservations_.end();) {
            it = it->second.expires <= t ? reservations_.erase(it) : std::next(it);
        }
        // An address whose budget is full again is forgotten.
        for (auto it = budgets_.begin(); it != budgets_.end();) {
            AddressBudget* b = budgetOf(it->first, t);
            it = b->tokens >= static_cast<double>(options_.failedHandshakeBurst)
                     ? budgets_.erase(it)
                     : std::next(it);
        }
        // glibc keeps freed small blocks for reuse: a receiver that held its byte limit in
        // small frames would leave the hub that big for good.
        if (freedSinceTrim_ >= kTrimAfterBytes) {
            freedSinceTrim_ = 0;
            ++trims_;
            malloc_trim(0);
        }
        log_.flush(t);
    }
}

void Server::Impl::drop(Connection& c, const std::string& reason) {
    if (c.dead)
        return;
    c.dead = true;
    if (c.deathReason.empty())
        c.deathReason = reason;
}

void Server::Impl::removeDead() {
    const TimePoint t = now();
    for (auto it = connections_.begin(); it != connections_.end();) {
        Connection& c = *it->second;
        if (!c.dead) {
            ++it;
            continue;
        }
        if (c.state == Connection::State::Registered) {
            if (logAllowed("module", spdlog::level::info, t))
                spdlog::info("hub: module '{}' ({}) left: {}", c.name, c.id, c.deathReason);
            auto byId = byId_.find(c.id);
            if (byId != byId_.end() && byId->second == &c) {
                byId_.erase(byId);
                reservations_[c.id] = Reservation{c.name, c.token, t + options_.reclaimWindow};
            }
            auto byName = byName_.find(c.name);
            if (byName != byName_.end() && byName->second == &c)
                byName_.erase(byName);
        } else if (logAllowed("connection", spdlog::level::info, t)) {
            spdlog::info("hub: connection from {} closed: {}", c.peer,
                         c.deathReason.empty() ? "before registering" : c.deathReason);
        }
        freedSinceTrim_ += c.chargedBytes;
        ::close(c.fd);
        it = connections_.erase(it);
    }
}

nlohmann::json Server::Impl::statsLocked() const {
    nlohmann::json modules = nlohmann::json::array();
    std::size_t registered = 0;
    for (const auto& [fd, cp] : connections_) {
        const Connection& c = *cp;
        if (c.state != Connection::State::Registered || c.dead)
            continue;
        ++registered;
        nlohmann::json subs = nlohmann::json::array();
        for (const Subscription& s : c.subscriptions) {
            nlohmann::json j{{"major", s.major}};
            if (s.minor)
                j["minor"] = *s.minor;
            if (!s.sender.empty())
                j["from"] = s.sender;
            subs.push_back(j);
        }
        modules.push_back({{"name", c.name},
                           {"id", c.id},
                           {"peer", c.peer},
                           {"queued_reliable", c.reliable.size()},
                           {"queued_latest_only", c.latest.size()},
                           {"queued_control", c.control.size()},
                           {"pending_bytes", c.pendingBytes()},
                           {"messages_in", c.messagesIn},
                           {"frames_out", c.messagesOut},
                           {"bytes_out", c.bytesOut},
                           {"rate_in_per_s", c.rateIn},
                           {"rate_out_per_s", c.rateOut},
                           {"dropped_latest_only", c.droppedLatest},
                           {"rejected_queue_full", c.rejectedFull},
                           {"dropped_reliable_publish", c.droppedReliablePublish},
                           {"charged_bytes", c.chargedBytes},
                           {"pings_busy", c.pingsBusy},
                           {"subscriptions", subs}});
    }
    nlohmann::json byMajor = nlohmann::json::object();
    for (const auto& [major, n] : dropsByMajor_)
        byMajor[std::to_string(major)] = n;
    return {{"uptime_s", toSeconds(now() - startedAt_)},
            {"port", port_},
            {"connections", connections_.size()},
            {"modules", registered},
            {"reliable_queue_limit", options_.reliableQueueLimit},
            {"receiver_byte_limit", options_.receiverByteLimit},
            {"max_connections", options_.maxConnections},
            {"reserved_ids", reservations_.size()},
            {"log_lines_suppressed", log_.suppressedTotal()},
            {"totals",
             {{"connections_accepted", accepted_},
              {"messages_in", messagesIn_},
              {"frames_out", messagesOut_},
              {"bytes_out", bytesOut_},
              {"dropped_latest_only", droppedLatest_},
              {"rejected_queue_full", rejectedFull_},
              {"dropped_reliable_publish", droppedReliablePublish_},
              {"no_such_target", noSuchTarget_},
              {"dropped_over_byte_limit", droppedOverByteLimit_},
              {"pings_busy", pingsBusy_},
              {"memory_trims", trims_},
              {"drops_by_major", byMajor}}},
            {"refusals",
             {{"wrong_secret", refusedAuth_},
              {"name_taken", refusedName_},
              {"protocol_error", protocolErrors_},
              {"handshake_deadline", handshakeTimeouts_},
              {"silent_dropped", silentDropped_},
              {"stalled_dropped", stalledDropped_},
              {"connection_cap", refusedConnectionCap_},
              {"rate_limited", refusedRateLimited_},
              {"accept_errors", acceptErrors_}}},
            {"per_module", modules}};
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
    if (impl_->options_.secret.size() < kMinSecretBytes) {
        throw std::invalid_argument(
            "hub secret is " + std::to_string(impl_->options_.secret.size()) + " bytes; at least " +
            std::to_string(kMinSecretBytes) + " are needed");
    }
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
    impl_->startedAt_ = impl_->lastTick_ = impl_->lastHeartbeat_ = impl_->now();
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
    for (auto& [fd, c] : impl_->connections_)
        ::close(fd);
    impl_->connections_.clear();
    impl_->byId_.clear();
    impl_->byName_.clear();
    detail::closeFd(impl_->listenFd_);
    detail::closeFd(impl_->wakeFd_);
    spdlog::info("hub: stopped");
}

std::uint16_t Server::port() const {
    return impl_->port_;
}

nlohmann::json Server::stats() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->statsLocked();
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
