#include "rosa/hub/routing_core.h"

#include <malloc.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <tuple>
#include <unordered_map>

#include "rosa/hub/protocol.h"

namespace rosa::hub {

using namespace wire;

namespace {

using Bytes = std::vector<std::uint8_t>;
using Shared = std::shared_ptr<const Bytes>;
// Latest-only slots are per (major, minor, sender).
using LatestKey = std::tuple<std::uint16_t, std::uint16_t, ModuleId>;

constexpr std::size_t kMaxControlQueue = 4096;
constexpr std::size_t kReadPauseControl = 1024;
constexpr std::size_t kMaxSubscriptions = 256;
// Charged per queued frame on top of its bytes (the shared pointer, the queue or map
// node), so that a flood of tiny frames meets the byte limit too.
constexpr std::size_t kFrameOverhead = 96;
// Freed queue memory is handed back to the system (malloc_trim) once this much is free.
constexpr std::size_t kTrimAfterBytes = 4u << 20;
constexpr std::size_t kMaxTrackedAddresses = 16384;
// IDs kept for gone modules at once; beyond it the one closest to lapsing goes first.
constexpr std::size_t kMaxReservations = 4096;

// A queued frame that knows what it costs: the hub's count of frame memory goes up when
// it is made and down when the last queue lets go of it, so a frame shared by many
// receivers counts once. One allocation (the aliasing constructor below).
struct CountedBytes {
    CountedBytes(Bytes b, std::size_t* live) : bytes(std::move(b)), live_(live) {
        *live_ += cost();
    }
    ~CountedBytes() { *live_ -= cost(); }
    CountedBytes(const CountedBytes&) = delete;
    CountedBytes& operator=(const CountedBytes&) = delete;
    std::size_t cost() const { return bytes.capacity() + kFrameOverhead; }
    Bytes bytes;

  private:
    std::size_t* live_;
};

bool subscriptionMatches(const Subscription& s, const Message& m) {
    return s.major == m.major && (!s.minor || *s.minor == m.minor) &&
           (s.sender.empty() || s.sender == m.senderName);
}

struct Connection {
    enum class State { Handshake, Authenticated, Registered };
    RoutingCore::Handle handle = -1;
    std::string peer;
    State state = State::Handshake;
    HubHandshake handshake;
    FrameDecoder decoder{kHandshakeMaxBody};
    TimePoint acceptedAt{}, lastHeard{}, lastSent{}, lastWriteProgress{};
    bool dead = false;
    bool closeAfterFlush = false;
    bool shed = false;  // closing to bring the hub under its memory budget
    std::string deathReason;
    // The decoder's memory as last counted in the hub's total (RoutingCore::Impl).
    std::size_t inputHeld = 0;
    // Since when the frame at the head of the input has been arriving unfinished.
    bool midFrame = false;
    TimePoint midFrameSince{};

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

class RoutingCore::Impl {
  public:
    Impl(ServerOptions options, TimePoint startedAt)
        : options_(std::move(options)),
          log_(options_.logBurst, options_.logWindow),
          startedAt_(startedAt),
          lastTick_(startedAt),
          lastHeartbeat_(startedAt) {}

    ServerOptions options_;
    LogLimiter log_;
    std::uint16_t port_ = 0;
    // Memory of every frame alive (CountedBytes) and of every decoder's buffer: held under
    // ServerOptions::memoryBudget. Declared before the connections, whose frames count
    // down into it as they go.
    std::size_t liveFrameBytes_ = 0;
    std::size_t inputBytes_ = 0;
    std::size_t peakMemory_ = 0;

    std::map<int, std::unique_ptr<Connection>> connections_;
    std::unordered_map<ModuleId, Connection*> byId_;
    std::unordered_map<std::string, Connection*> byName_;
    std::map<ModuleId, Reservation> reservations_;
    ModuleId nextId_ = 1;
    TimePoint startedAt_, lastTick_, lastHeartbeat_;

    std::uint64_t messagesIn_ = 0, messagesOut_ = 0, bytesOut_ = 0, droppedLatest_ = 0,
                  rejectedFull_ = 0, droppedReliablePublish_ = 0, noSuchTarget_ = 0;
    std::map<std::uint16_t, std::uint64_t> dropsByMajor_;
    std::uint64_t refusedAuth_ = 0, refusedName_ = 0, protocolErrors_ = 0, handshakeTimeouts_ = 0,
                  silentDropped_ = 0, stalledDropped_ = 0, accepted_ = 0;
    std::uint64_t refusedConnectionCap_ = 0, refusedRateLimited_ = 0, acceptErrors_ = 0,
                  pingsBusy_ = 0, droppedOverByteLimit_ = 0, trims_ = 0;
    std::uint64_t droppedOverBudget_ = 0, shedOverBudget_ = 0, frameDeadlines_ = 0;
    std::unordered_map<std::string, AddressBudget> budgets_;
    std::size_t freedSinceTrim_ = 0;
    // Lines below the log level are neither written nor counted.
    bool logAllowed(const char* kind, spdlog::level::level_enum level, TimePoint t) {
        return spdlog::should_log(level) && log_.allow(kind, t);
    }

    Shared share(Bytes bytes) {
        auto counted = std::make_shared<const CountedBytes>(std::move(bytes), &liveFrameBytes_);
        return Shared(counted, &counted->bytes);
    }
    std::size_t memoryHeld() const { return liveFrameBytes_ + inputBytes_; }
    // Counts the connection's decoder memory again, and whether its head frame is
    // arriving unfinished (`consumed`: whole frames were taken, so a new one began now).
    void noteInput(Connection& c, bool consumed, TimePoint t) {
        const std::size_t held = c.decoder.heldBytes();
        inputBytes_ = inputBytes_ - c.inputHeld + held;
        c.inputHeld = held;
        const bool mid = c.decoder.midFrame();
        if (mid && (!c.midFrame || consumed))
            c.midFrameSince = t;
        c.midFrame = mid;
        peakMemory_ = std::max(peakMemory_, memoryHeld());
    }
    // Empties every queue of `c` but a frame already partly written (the stream must
    // stay whole for what is sent after it), and its input; the memory goes back.
    void emptyQueues(Connection& c) {
        for (const auto& f : c.control)
            release(c, f);
        for (const auto& f : c.reliable)
            release(c, f);
        for (const auto& [key, f] : c.latest)
            release(c, f);
        c.control.clear();
        c.reliable.clear();
        c.latest.clear();
        c.latestOrder.clear();
        while (c.inflight.size() > (c.offset > 0 ? 1u : 0u)) {
            release(c, c.inflight.back());
            c.inflight.pop_back();
        }
        c.decoder.clear();
        inputBytes_ -= c.inputHeld;
        c.inputHeld = 0;
        c.midFrame = false;
    }
    // Tells the peer why (Error `code`, `text`) and closes the connection once that is
    // written; nothing more is read from it.
    void closeWithError(Connection& c, ErrorCode code, const std::string& text, TimePoint t) {
        emptyQueues(c);
        c.deathReason = text;
        c.closeAfterFlush = true;
        sendControl(c, encodeFrame(FrameType::Error, encode(ErrorBody{0, code, text})), t);
    }
    void enforceBudget(TimePoint t);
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
                     .emplace(address,
                              AddressBudget{static_cast<double>(options_.failedHandshakeBurst), t})
                     .first;
        }
        AddressBudget& b = it->second;
        const double refill =
            options_.failedHandshakeRefill.count() > 0
                ? toSeconds(t - b.updated) / toSeconds(options_.failedHandshakeRefill)
                : static_cast<double>(options_.failedHandshakeBurst);
        b.tokens = std::min(static_cast<double>(options_.failedHandshakeBurst), b.tokens + refill);
        b.updated = t;
        return &b;
    }
    void forwardPing(Connection& origin, PingBody ping, TimePoint t);
    void forwardPong(Connection& target, const PongBody& pong, TimePoint t);

    Connection* find(Handle handle) const {
        auto it = connections_.find(handle);
        return it == connections_.end() ? nullptr : it->second.get();
    }
    void decodeFrames(Connection& c, TimePoint t);
    void refuseProtocol(Connection& c, const ProtocolError& e, TimePoint t);
    // A module with this many answers waiting is not read from until it takes them: a
    // flood of requests slows its sender down instead of filling the hub.
    static bool readPaused(const Connection& c) { return c.control.size() >= kReadPauseControl; }
    void handleFrame(Connection& c, Frame& frame, TimePoint t);
    void handleRegister(Connection& c, const RegisterBody& body, TimePoint t);
    void handleMessage(Connection& c, MessageBody body, TimePoint t);
    void pendingOutput(Connection& c, std::vector<Span>& out);
    void written(Connection& c, std::size_t bytes, TimePoint t);
    void timers(TimePoint t);
    void drop(Connection& c, const std::string& reason);
    std::vector<Handle> removeDead(TimePoint t);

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
                if (c.chargedBytes - std::min(c.chargedBytes, it->second->size()) + frame->size() <=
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
        if (c.reliable.size() >= options_.reliableQueueLimit ||
            !makeRoom(c, frame->size(), m.major))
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
    nlohmann::json statsLocked(TimePoint t) const;
};

void RoutingCore::Impl::decodeFrames(Connection& c, TimePoint t) {
    bool consumed = false;
    try {
        while (!c.dead && !c.closeAfterFlush && !readPaused(c)) {
            auto frame = c.decoder.next();
            if (!frame)
                break;
            consumed = true;
            handleFrame(c, *frame, t);
        }
    } catch (const ProtocolError& e) {
        refuseProtocol(c, e, t);
    }
    if (!c.dead)
        noteInput(c, consumed, t);
}

// Over the budget, the connection holding the most (its queued bytes plus its input) is
// shed first: its latest-only frames are dropped (counted as drops); if it has none, it
// is closed with Error TooManyRequests (its queues emptied at once); if it is already
// closing and still the largest, it is closed without waiting to tell it.
void RoutingCore::Impl::enforceBudget(TimePoint t) {
    peakMemory_ = std::max(peakMemory_, memoryHeld());
    while (memoryHeld() > options_.memoryBudget) {
        Connection* worst = nullptr;
        std::size_t worstBytes = 0;
        for (auto& [handle, cp] : connections_) {
            const std::size_t held = cp->chargedBytes + cp->inputHeld;
            if (!cp->dead && held > worstBytes) {
                worst = cp.get();
                worstBytes = held;
            }
        }
        if (worst == nullptr)
            return;
        Connection& c = *worst;
        if (!c.latest.empty()) {
            const std::size_t n = c.latest.size();
            for (const auto& [key, f] : c.latest) {
                ++dropsByMajor_[std::get<0>(key)];
                release(c, f);
            }
            c.latest.clear();
            c.latestOrder.clear();
            c.droppedLatest += n;
            droppedLatest_ += n;
            droppedOverBudget_ += n;
            continue;
        }
        ++shedOverBudget_;
        if (logAllowed("memory budget", spdlog::level::warn, t)) {
            spdlog::warn(
                "hub: closing {}{}: the hub holds {} bytes, over its {}-byte budget, "
                "and this connection the most ({} bytes)",
                c.peer, c.name.empty() ? "" : " ('" + c.name + "')", memoryHeld(),
                options_.memoryBudget, worstBytes);
        }
        if (c.shed || c.closeAfterFlush) {
            emptyQueues(c);
            drop(c, "over the hub's memory budget");
            c.inflight.clear();
            c.chargedBytes = 0;
            continue;
        }
        c.shed = true;
        closeWithError(c, ErrorCode::TooManyRequests,
                       "the hub's memory budget is spent and this connection held the most (" +
                           std::to_string(worstBytes) + " bytes): closing it",
                       t);
    }
}

void RoutingCore::Impl::refuseProtocol(Connection& c, const ProtocolError& e, TimePoint t) {
    ++protocolErrors_;
    if (logAllowed("protocol error", spdlog::level::warn, t)) {
        spdlog::warn("hub: refused {}{}: protocol error: {}", c.peer,
                     c.name.empty() ? "" : " (" + c.name + ")", e.what());
    }
    drop(c, std::string("protocol error: ") + e.what());
}

void RoutingCore::Impl::handleFrame(Connection& c, Frame& frame, TimePoint t) {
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
        handleRegister(c, decodeRegister(frame.body), t);
        return;
    }
    switch (frame.type) {
        case FrameType::Message: {
            handleMessage(c, decodeMessage(frame.body), t);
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
            // Bounded so that the module list every ListModules caller gets stays bounded
            // (kMaxModuleListEntryBytes per module); a larger declaration is refused and
            // the module keeps the one it had.
            std::string wrong;
            if (body.services.size() > kMaxServices) {
                wrong = std::to_string(body.services.size()) + " services declared; at most " +
                        std::to_string(kMaxServices) + " are kept";
            }
            for (std::size_t i = 0; i < body.services.size() && wrong.empty(); ++i) {
                if (body.services[i].description.size() > kMaxServiceDescriptionBytes) {
                    wrong = "service " + std::to_string(i) + "'s description is " +
                            std::to_string(body.services[i].description.size()) +
                            " bytes; at most " + std::to_string(kMaxServiceDescriptionBytes) +
                            " are kept";
                }
            }
            if (!wrong.empty()) {
                sendControl(
                    c,
                    encodeFrame(FrameType::Error,
                                encode(ErrorBody{body.requestId, ErrorCode::BadRequest, wrong})),
                    t);
                return;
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
                            encode(StatsReplyBody{request.requestId, statsLocked(t).dump()})),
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
void RoutingCore::Impl::forwardPing(Connection& target, PingBody ping, TimePoint t) {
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
void RoutingCore::Impl::forwardPong(Connection& target, const PongBody& pong, TimePoint t) {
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

void RoutingCore::Impl::handleRegister(Connection& c, const RegisterBody& body, TimePoint t) {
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
                spdlog::warn("hub: refused {}: name '{}' is held by live module {}", c.peer,
                             body.name, holder->id);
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
        // IDs count up from 1 and wrap past 0xFFFFFFFF back to 1 (never 0, "none"),
        // skipping every ID live or reserved: at most maxConnections + reservations of
        // the 2^32 - 1 are taken, so the search ends.
        while (nextId_ == kNoModule || byId_.count(nextId_) != 0 ||
               reservations_.count(nextId_) != 0)
            ++nextId_;
        id = nextId_++;
        token = randomArray<kTokenBytes>();
    } else if (id >= nextId_) {
        // New IDs continue after an adopted one (a module back after a hub restart), so a
        // newcomer does not take the ID of one still on its way back; past the top they
        // wrap to 1.
        nextId_ = id + 1;
    }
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

void RoutingCore::Impl::handleMessage(Connection& c, MessageBody body, TimePoint t) {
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

void RoutingCore::Impl::pendingOutput(Connection& c, std::vector<Span>& out) {
    constexpr std::size_t kMaxBatch = 64;
    constexpr std::size_t kMaxBatchBytes = 256 * 1024;
    out.clear();
    if (c.dead)
        return;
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
    for (const auto& f : c.inflight) {
        const std::size_t skip = out.empty() ? c.offset : 0;
        out.push_back(Span{f->data() + skip, f->size() - skip});
    }
}

void RoutingCore::Impl::written(Connection& c, std::size_t bytes, TimePoint t) {
    c.bytesOut += bytes;
    bytesOut_ += bytes;
    c.lastWriteProgress = c.lastSent = t;
    std::size_t left = bytes;
    while (left > 0 && !c.inflight.empty()) {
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
    // Frames held back while its answers waited, now that they are being taken.
    if (!c.dead && !readPaused(c) && c.decoder.buffered() > 0)
        decodeFrames(c, t);
}

void RoutingCore::Impl::timers(TimePoint t) {
    for (auto& [handle, cp] : connections_) {
        Connection& c = *cp;
        if (c.dead)
            continue;
        if (c.midFrame && !c.closeAfterFlush && t - c.midFrameSince > options_.frameTimeout) {
            ++frameDeadlines_;
            if (logAllowed("frame deadline", spdlog::level::warn, t)) {
                spdlog::warn("hub: closing {}{}: a frame left unfinished for {:.1f} s", c.peer,
                             c.name.empty() ? "" : " ('" + c.name + "')",
                             toSeconds(t - c.midFrameSince));
            }
            closeWithError(c, ErrorCode::BadRequest,
                           fmt::format("a frame was left unfinished for more than {:g} s",
                                       toSeconds(options_.frameTimeout)),
                           t);
            continue;
        }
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
        for (auto& [handle, cp] : connections_) {
            Connection& c = *cp;
            if (!c.dead && c.state == Connection::State::Registered && !c.hasOutput() &&
                t - c.lastSent >= options_.heartbeatInterval) {
                sendControl(c, encodeFrame(FrameType::Heartbeat, {}), t);
            }
        }
    }
    if (t - lastTick_ >= std::chrono::seconds(1)) {
        const double seconds = toSeconds(t - lastTick_);
        lastTick_ = t;
        for (auto& [handle, cp] : connections_) {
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

void RoutingCore::Impl::drop(Connection& c, const std::string& reason) {
    if (c.dead)
        return;
    c.dead = true;
    if (c.deathReason.empty())
        c.deathReason = reason;
}

std::vector<RoutingCore::Handle> RoutingCore::Impl::removeDead(TimePoint t) {
    std::vector<Handle> closed;
    for (auto it = connections_.begin(); it != connections_.end();) {
        Connection& c = *it->second;
        if (!c.dead && c.closeAfterFlush && !c.hasOutput())
            c.dead = true;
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
                if (reservations_.size() >= kMaxReservations) {
                    reservations_.erase(std::min_element(reservations_.begin(), reservations_.end(),
                                                         [](const auto& a, const auto& b) {
                                                             return a.second.expires <
                                                                    b.second.expires;
                                                         }));
                }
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
        inputBytes_ -= c.inputHeld;
        closed.push_back(c.handle);
        it = connections_.erase(it);
    }
    return closed;
}

nlohmann::json RoutingCore::Impl::statsLocked(TimePoint t) const {
    nlohmann::json modules = nlohmann::json::array();
    std::size_t registered = 0;
    for (const auto& [handle, cp] : connections_) {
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
                           {"input_bytes", c.inputHeld},
                           {"pings_busy", c.pingsBusy},
                           {"subscriptions", subs}});
    }
    nlohmann::json byMajor = nlohmann::json::object();
    for (const auto& [major, n] : dropsByMajor_)
        byMajor[std::to_string(major)] = n;
    return {{"uptime_s", toSeconds(t - startedAt_)},
            {"port", port_},
            {"connections", connections_.size()},
            {"modules", registered},
            {"reliable_queue_limit", options_.reliableQueueLimit},
            {"receiver_byte_limit", options_.receiverByteLimit},
            {"max_connections", options_.maxConnections},
            {"memory",
             {{"budget_bytes", options_.memoryBudget},
              {"held_bytes", memoryHeld()},
              {"frame_bytes", liveFrameBytes_},
              {"input_bytes", inputBytes_},
              {"peak_bytes", peakMemory_},
              {"dropped_latest_only", droppedOverBudget_},
              {"connections_shed", shedOverBudget_}}},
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
              {"frame_deadline", frameDeadlines_},
              {"memory_budget", shedOverBudget_},
              {"silent_dropped", silentDropped_},
              {"stalled_dropped", stalledDropped_},
              {"connection_cap", refusedConnectionCap_},
              {"rate_limited", refusedRateLimited_},
              {"accept_errors", acceptErrors_}}},
            {"per_module", modules}};
}

RoutingCore::RoutingCore(ServerOptions options, TimePoint startedAt)
    : impl_(std::make_unique<Impl>(std::move(options), startedAt)) {
    validateOptions(impl_->options_);
}

RoutingCore::~RoutingCore() = default;

bool RoutingCore::open(Handle handle, const std::string& peer, TimePoint t) {
    Impl& d = *impl_;
    if (d.connections_.size() >= d.options_.maxConnections) {
        ++d.refusedConnectionCap_;
        if (d.logAllowed("connection cap", spdlog::level::warn, t)) {
            spdlog::warn("hub: refused {}: {} connections are open (the limit)", peer,
                         d.connections_.size());
        }
        return false;
    }
    if (AddressBudget* budget = d.budgetOf(addressOf(peer), t);
        budget != nullptr && budget->tokens < 1) {
        ++d.refusedRateLimited_;
        if (d.logAllowed("rate limited", spdlog::level::warn, t)) {
            spdlog::warn("hub: refused {}: too many failed handshakes from {}", peer,
                         addressOf(peer));
        }
        return false;
    }
    auto c = std::make_unique<Connection>(d.options_.secret, randomArray<kNonceBytes>());
    c->handle = handle;
    c->peer = peer;
    c->acceptedAt = c->lastHeard = c->lastSent = c->lastWriteProgress = t;
    ++d.accepted_;
    if (d.logAllowed("connection", spdlog::level::info, t))
        spdlog::info("hub: connection from {}", c->peer);
    d.connections_[handle] = std::move(c);
    return true;
}

TimePoint RoutingCore::acceptFailed(int error, TimePoint t) {
    Impl& d = *impl_;
    ++d.acceptErrors_;
    if (d.logAllowed("accept failed", spdlog::level::warn, t)) {
        spdlog::warn("hub: accept failed: {}; pausing accepts for {:.1f} s", std::strerror(error),
                     toSeconds(d.options_.acceptPause));
    }
    return t + d.options_.acceptPause;
}

void RoutingCore::received(Handle handle, const std::uint8_t* data, std::size_t size, TimePoint t) {
    Connection* c = impl_->find(handle);
    // A connection being closed reads nothing more (its input would only grow).
    if (c == nullptr || c->dead || c->closeAfterFlush)
        return;
    c->lastHeard = t;
    try {
        c->decoder.feed(data, size);
    } catch (const ProtocolError& e) {
        impl_->refuseProtocol(*c, e, t);
        return;
    }
    impl_->decodeFrames(*c, t);
    impl_->enforceBudget(t);
}

void RoutingCore::failed(Handle handle, const std::string& reason) {
    if (Connection* c = impl_->find(handle); c != nullptr)
        impl_->drop(*c, reason);
}

bool RoutingCore::wantsInput(Handle handle) const {
    const Connection* c = impl_->find(handle);
    return c != nullptr && !c->dead && !c->closeAfterFlush && !Impl::readPaused(*c);
}

bool RoutingCore::hasOutput(Handle handle) const {
    const Connection* c = impl_->find(handle);
    return c != nullptr && !c->dead && c->hasOutput();
}

void RoutingCore::pendingOutput(Handle handle, std::vector<Span>& out) {
    out.clear();
    if (Connection* c = impl_->find(handle); c != nullptr)
        impl_->pendingOutput(*c, out);
}

void RoutingCore::written(Handle handle, std::size_t bytes, TimePoint t) {
    if (Connection* c = impl_->find(handle); c != nullptr) {
        impl_->written(*c, bytes, t);
        impl_->enforceBudget(t);
    }
}

void RoutingCore::tick(TimePoint t) {
    impl_->timers(t);
    impl_->enforceBudget(t);
}

std::vector<RoutingCore::Handle> RoutingCore::takeClosed(TimePoint t) {
    return impl_->removeDead(t);
}

nlohmann::json RoutingCore::stats(TimePoint t) const {
    return impl_->statsLocked(t);
}

void RoutingCore::setPort(std::uint16_t port) {
    impl_->port_ = port;
}

}  // namespace rosa::hub
