#include "rosa/hub/client.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>

#include "rosa/hub/protocol.h"
#include "socket_util.h"

namespace rosa::hub {

using namespace std::chrono_literals;

using namespace wire;

namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr std::size_t kOutboxLimitBytes = 64u << 20;

int toMs(Duration d) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(d).count();
    return static_cast<int>(std::clamp<long long>(ms, 0, 1 << 30));
}

std::string hex(const Token& token) {
    static const char* digits = "0123456789abcdef";
    std::string s;
    for (std::uint8_t b : token) {
        s += digits[b >> 4];
        s += digits[b & 15];
    }
    return s;
}

}  // namespace

bool Filter::matches(const Message& message) const {
    return (!major || *major == message.major) && (!minor || *minor == message.minor) &&
           (sender.empty() || sender == message.senderName);
}

const char* toString(SendStatus status) {
    switch (status) {
        case SendStatus::Queued:
            return "queued";
        case SendStatus::QueueFull:
            return "queue full";
        case SendStatus::NoSuchTarget:
            return "no such target";
        case SendStatus::NotConnected:
            return "not connected";
        case SendStatus::Timeout:
            return "timed out";
    }
    return "?";
}

const char* toString(LinkState state) {
    switch (state) {
        case LinkState::Disconnected:
            return "disconnected";
        case LinkState::Connected:
            return "connected";
        case LinkState::Reconnecting:
            return "reconnecting";
    }
    return "?";
}

class Client::Impl {
  public:
    struct Pending {
        bool done = false;
        bool failed = false;  // the link went down first
        Frame reply;
        TimePoint sentAt{};
        TimePoint answeredAt{};
    };

    explicit Impl(const ClientOptions& options) : options_(options), rng_(std::random_device{}()) {
        eventFd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
        wakeFd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    }
    ~Impl() {
        detail::closeFd(eventFd_);
        detail::closeFd(wakeFd_);
    }

    const ClientOptions& options_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;  // pending answers, inbox, state
    LinkState state_ = LinkState::Disconnected;
    ModuleId id_ = kNoModule;
    Token token_{};
    std::vector<Subscription> subscriptions_;
    std::vector<Service> services_;
    std::deque<Message> inbox_;
    std::unordered_map<std::uint32_t, Pending> pending_;
    std::uint32_t nextRequest_ = 1;
    ClientStats stats_;
    std::function<void(LinkState)> callback_;
    int eventFd_ = -1;
    int wakeFd_ = -1;
    std::thread thread_;
    std::atomic<bool> stopping_{false};
    bool firstDone_ = false;
    std::optional<HubError> firstError_;
    std::mt19937 rng_;

    // The socket's output: callers write to it directly when nothing is waiting (no
    // thread hop on the fast path); the rest waits in out_ for the I/O thread.
    std::mutex writeMutex_;
    bool directOk_ = false;  // fd_ is registered and non-blocking
    Bytes out_;
    std::size_t outOffset_ = 0;
    TimePoint lastSent_{};

    // Owned by the I/O thread.
    int fd_ = -1;
    FrameDecoder decoder_{kHandshakeMaxBody};
    TimePoint lastHeard_{};
    Duration heartbeat_ = 2s;

    static TimePoint now() { return SteadyClock::instance().now(); }

    void signalEvent() {
        const std::uint64_t one = 1;
        (void)!::write(eventFd_, &one, sizeof one);
    }
    void wake() {
        const std::uint64_t one = 1;
        (void)!::write(wakeFd_, &one, sizeof one);
    }

    void setState(LinkState state) {
        std::function<void(LinkState)> callback;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (state_ == state)
                return;
            state_ = state;
            callback = callback_;
        }
        changed_.notify_all();
        signalEvent();
        if (callback)
            callback(state);
    }

    // Writes a frame, or queues what the socket does not take at once for the I/O thread.
    // False when the link is down or the output backlog is over its limit.
    bool submit(const Bytes& frame) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (state_ != LinkState::Connected)
                return false;
        }
        std::lock_guard<std::mutex> lock(writeMutex_);
        if (out_.size() - outOffset_ + frame.size() > kOutboxLimitBytes)
            return false;
        std::size_t written = 0;
        if (directOk_ && outOffset_ == out_.size()) {
            const ssize_t n = ::send(fd_, frame.data(), frame.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
            if (n > 0) {
                written = static_cast<std::size_t>(n);
                lastSent_ = now();
            }
            if (written == frame.size())
                return true;
        }
        out_.insert(out_.end(), frame.begin() + static_cast<std::ptrdiff_t>(written), frame.end());
        wake();
        return true;
    }

    // Sends a request and waits for the hub's answer. Empty when the link is down, the
    // answer does not come in time (timedOut set), or the link drops first.
    std::optional<Pending> request(FrameType type, const std::function<Bytes(std::uint32_t)>& body,
                                   Duration timeout, bool* timedOut = nullptr) {
        std::unique_lock<std::mutex> lock(mutex_);
        if (state_ != LinkState::Connected)
            return std::nullopt;
        const std::uint32_t requestId = nextRequest_++;
        if (nextRequest_ == 0)
            nextRequest_ = 1;
        pending_[requestId].sentAt = now();
        lock.unlock();
        if (!submit(encodeFrame(type, body(requestId)))) {
            lock.lock();
            pending_.erase(requestId);
            return std::nullopt;
        }
        lock.lock();
        const bool answered = changed_.wait_for(lock, timeout, [&] {
            auto it = pending_.find(requestId);
            return it == pending_.end() || it->second.done || it->second.failed;
        });
        auto it = pending_.find(requestId);
        std::optional<Pending> result;
        if (answered && it != pending_.end() && it->second.done)
            result = std::move(it->second);
        if (!answered && timedOut != nullptr)
            *timedOut = true;
        if (it != pending_.end())
            pending_.erase(it);
        return result;
    }

    // ---- I/O thread ----
    void run();
    void establish();
    void serve();
    Frame readFrameBlocking(TimePoint deadline);
    void writeBlocking(const Bytes& frame);
    void dispatch(Frame& frame);
    // Messages are pushed by the I/O thread a read at a time and announced once per read.
    void pushInbox(Message message);
    void announceInbox();
    bool inboxGrew_ = false;
    void dropLink();
};

void Client::Impl::run() {
    Duration backoff = options_.backoffInitial;
    bool first = true;
    while (!stopping_) {
        try {
            establish();
        } catch (const HubError& e) {
            detail::closeFd(fd_);
            if (first) {
                std::lock_guard<std::mutex> lock(mutex_);
                firstError_ = e;
                firstDone_ = true;
                changed_.notify_all();
                return;
            }
            spdlog::warn("hub client '{}': reconnect failed: {}", options_.moduleName, e.what());
            std::uniform_real_distribution<double> jitter(0.75, 1.25);
            const Duration wait = fromSeconds(toSeconds(backoff) * jitter(rng_));
            pollfd p{wakeFd_, POLLIN, 0};
            poll(&p, 1, toMs(wait));
            std::uint64_t value = 0;
            (void)!::read(wakeFd_, &value, sizeof value);
            backoff = std::min(backoff * 2, options_.backoffMax);
            continue;
        }
        if (first) {
            std::lock_guard<std::mutex> lock(mutex_);
            firstDone_ = true;
            changed_.notify_all();
            first = false;
        } else {
            std::lock_guard<std::mutex> lock(mutex_);
            ++stats_.reconnects;
        }
        backoff = options_.backoffInitial;
        serve();
        dropLink();
        if (stopping_ || !options_.autoReconnect)
            break;
        setState(LinkState::Reconnecting);
    }
    setState(LinkState::Disconnected);
}

void Client::Impl::dropLink() {
    {
        std::lock_guard<std::mutex> lock(writeMutex_);
        directOk_ = false;
        detail::closeFd(fd_);
        out_.clear();
        outOffset_ = 0;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, p] : pending_)
        p.failed = true;
    changed_.notify_all();
}

Frame Client::Impl::readFrameBlocking(TimePoint deadline) {
    while (true) {
        if (auto frame = decoder_.next())
            return std::move(*frame);
        const TimePoint t = now();
        if (t >= deadline)
            throw HubError(HubError::Kind::Timeout, "the hub did not answer in time");
        pollfd p{fd_, POLLIN, 0};
        const int ready = poll(&p, 1, std::max(1, toMs(deadline - t)));
        if (ready < 0 && errno == EINTR)
            continue;
        if (ready <= 0)
            continue;
        std::uint8_t buffer[16384];
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n == 0)
            throw HubError(HubError::Kind::Closed, "the hub closed the connection");
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN)
                continue;
            throw HubError(HubError::Kind::Closed,
                           std::string("read failed: ") + std::strerror(errno));
        }
        lastHeard_ = now();
        try {
            decoder_.feed(buffer, static_cast<std::size_t>(n));
        } catch (const ProtocolError& e) {
            throw HubError(HubError::Kind::Protocol,
                           std::string("bad frame from the hub: ") + e.what());
        }
    }
}

void Client::Impl::writeBlocking(const Bytes& frame) {
    std::size_t done = 0;
    while (done < frame.size()) {
        const ssize_t n = ::send(fd_, frame.data() + done, frame.size() - done, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw HubError(HubError::Kind::Closed,
                           std::string("write failed: ") + std::strerror(errno));
        }
        done += static_cast<std::size_t>(n);
    }
}

void Client::Impl::establish() {
    const TimePoint deadline = now() + options_.connectTimeout;
    try {
        fd_ = detail::connectTcp(options_.hub, options_.connectTimeout);
    } catch (const std::exception& e) {
        throw HubError(HubError::Kind::Unreachable, e.what());
    }
    decoder_ = FrameDecoder(kHandshakeMaxBody);
    lastHeard_ = now();
    ClientHandshake handshake(options_.secret, randomArray<kNonceBytes>());
    writeBlocking(handshake.hello());
    while (handshake.verdict() == ClientHandshake::Verdict::InProgress) {
        Frame frame = readFrameBlocking(deadline);
        std::vector<Bytes> replies;
        try {
            replies = handshake.onFrame(frame);
        } catch (const ProtocolError& e) {
            throw HubError(HubError::Kind::Protocol, std::string("handshake: ") + e.what());
        }
        for (const Bytes& reply : replies)
            writeBlocking(reply);
    }
    if (handshake.verdict() == ClientHandshake::Verdict::Refused) {
        throw HubError(HubError::Kind::AuthRefused, "authentication with the hub at " +
                                                        options_.hub.toString() +
                                                        " failed: " + handshake.refusal());
    }
    RegisterBody registration;
    std::vector<Subscription> subscriptions;
    std::vector<Service> services;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        registration.name = options_.moduleName;
        registration.reclaimId = id_;
        registration.token = token_;
        subscriptions = subscriptions_;
        services = services_;
    }
    writeBlocking(encodeFrame(FrameType::Register, encode(registration)));
    decoder_.setMaxBody(0xFFFFFFFFu);  // the hub is trusted once it proved the secret
    RegisteredBody registered;
    while (true) {
        Frame frame = readFrameBlocking(deadline);
        if (frame.type == FrameType::Registered) {
            registered = decodeRegistered(frame.body);
            break;
        }
        if (frame.type == FrameType::Error) {
            const ErrorBody error = decodeError(frame.body);
            throw HubError(
                error.code == ErrorCode::NameTaken ? HubError::Kind::NameTaken
                                                   : HubError::Kind::Protocol,
                "the hub refused to register '" + options_.moduleName + "': " + error.text);
        }
        if (frame.type != FrameType::Heartbeat) {
            throw HubError(HubError::Kind::Protocol,
                           std::string("expected Registered, got ") + toString(frame.type));
        }
    }
    heartbeat_ = std::chrono::milliseconds(std::max<std::uint32_t>(registered.heartbeatMs, 100));
    // Replay what this module had asked for, and wait until the hub has it: a message
    // published right after the link is back must reach us.
    std::size_t acks = 0;
    for (const Subscription& s : subscriptions) {
        writeBlocking(encodeFrame(FrameType::Subscribe, encode(SubscribeBody{0, s})));
        ++acks;
    }
    if (!services.empty()) {
        writeBlocking(encodeFrame(FrameType::DeclareServices, encode(ServicesBody{0, services})));
        ++acks;
    }
    while (acks > 0) {
        Frame frame = readFrameBlocking(deadline);
        if (frame.type == FrameType::Ack) {
            --acks;
        } else if (frame.type == FrameType::Error) {
            spdlog::warn("hub client '{}': replay refused: {}", options_.moduleName,
                         decodeError(frame.body).text);
            --acks;
        } else {
            dispatch(frame);
            announceInbox();
        }
    }
    detail::setNonBlocking(fd_, true);
    {
        std::lock_guard<std::mutex> lock(writeMutex_);
        out_.clear();
        outOffset_ = 0;
        directOk_ = true;
        lastSent_ = now();
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        id_ = registered.id;
        token_ = registered.token;
    }
    spdlog::info("hub client '{}': registered as ID {} at {}", options_.moduleName, registered.id,
                 options_.hub.toString());
    setState(LinkState::Connected);
}

void Client::Impl::pushInbox(Message message) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (inbox_.size() >= options_.inboxCapacity) {
            inbox_.pop_front();
            ++stats_.inboxDrops;
        }
        inbox_.push_back(std::move(message));
        ++stats_.received;
    }
    inboxGrew_ = true;
}

void Client::Impl::announceInbox() {
    if (!inboxGrew_)
        return;
    inboxGrew_ = false;
    changed_.notify_all();
    signalEvent();
}

void Client::Impl::dispatch(Frame& frame) {
    std::uint32_t requestId = 0;
    switch (frame.type) {
        case FrameType::Message:
            pushInbox(std::move(decodeMessage(frame.body).message));
            return;
        case FrameType::Ping: {
            const PingBody ping = decodePing(frame.body);
            const Bytes pong = encodeFrame(
                FrameType::Pong, encode(PongBody{ping.requestId, ping.originId, PingStatus::Ok}));
            std::lock_guard<std::mutex> lock(writeMutex_);
            out_.insert(out_.end(), pong.begin(), pong.end());
            return;
        }
        case FrameType::Heartbeat:
            return;
        case FrameType::SendResult:
            requestId = decodeSendResult(frame.body).requestId;
            break;
        case FrameType::Ack:
            requestId = decodeAck(frame.body).requestId;
            break;
        case FrameType::ModuleList:
            requestId = decodeModuleList(frame.body).requestId;
            break;
        case FrameType::StatsReply:
            requestId = decodeStatsReply(frame.body).requestId;
            break;
        case FrameType::Error: {
            const ErrorBody error = decodeError(frame.body);
            requestId = error.requestId;
            // Request 0: the hub is closing the link and says why (memory budget, a frame
            // left unfinished).
            if (requestId == 0)
                spdlog::warn("hub client '{}': the hub says: {}", options_.moduleName, error.text);
            break;
        }
        case FrameType::Pong:
            requestId = decodePong(frame.body).requestId;
            break;
        default:
            throw ProtocolError(std::string("the hub sent an unexpected ") + toString(frame.type));
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = pending_.find(requestId);
        if (it == pending_.end())
            return;  // answered after the caller gave up
        it->second.done = true;
        it->second.answeredAt = now();
        it->second.reply = std::move(frame);
    }
    changed_.notify_all();
}

void Client::Impl::serve() {
    const Duration linkTimeout = std::max<Duration>(heartbeat_ * 5, 1s);
    std::uint8_t buffer[65536];
    while (!stopping_) {
        bool waiting = false;
        {
            std::lock_guard<std::mutex> lock(writeMutex_);
            while (outOffset_ < out_.size()) {
                const ssize_t n = ::send(fd_, out_.data() + outOffset_, out_.size() - outOffset_,
                                         MSG_NOSIGNAL | MSG_DONTWAIT);
                if (n < 0) {
                    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                        break;
                    spdlog::warn("hub client '{}': write failed: {}", options_.moduleName,
                                 std::strerror(errno));
                    return;
                }
                outOffset_ += static_cast<std::size_t>(n);
                lastSent_ = now();
            }
            if (outOffset_ == out_.size()) {
                out_.clear();
                outOffset_ = 0;
            } else if (outOffset_ > (1u << 20)) {
                out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(outOffset_));
                outOffset_ = 0;
            }
            waiting = !out_.empty();
        }
        pollfd fds[2] = {{fd_, static_cast<short>(POLLIN | (waiting ? POLLOUT : 0)), 0},
                         {wakeFd_, POLLIN, 0}};
        const int ready = poll(fds, 2, std::max(10, toMs(heartbeat_ / 4)));
        if (ready < 0 && errno != EINTR)
            return;
        if (fds[1].revents & POLLIN) {
            std::uint64_t value = 0;
            (void)!::read(wakeFd_, &value, sizeof value);
        }
        if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
            for (int round = 0; round < 16; ++round) {
                const ssize_t n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
                if (n == 0) {
                    spdlog::warn("hub client '{}': the hub closed the link", options_.moduleName);
                    return;
                }
                if (n < 0) {
                    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                        break;
                    spdlog::warn("hub client '{}': read failed: {}", options_.moduleName,
                                 std::strerror(errno));
                    return;
                }
                lastHeard_ = now();
                try {
                    decoder_.feed(buffer, static_cast<std::size_t>(n));
                    while (auto frame = decoder_.next())
                        dispatch(*frame);
                    announceInbox();
                } catch (const ProtocolError& e) {
                    spdlog::warn("hub client '{}': bad frame from the hub: {}", options_.moduleName,
                                 e.what());
                    return;
                }
                if (static_cast<std::size_t>(n) < sizeof buffer)
                    break;
            }
        }
        const TimePoint t = now();
        if (t - lastHeard_ > linkTimeout) {
            spdlog::warn("hub client '{}': nothing from the hub for {:.1f} s; reconnecting",
                         options_.moduleName, toSeconds(t - lastHeard_));
            return;
        }
        std::lock_guard<std::mutex> lock(writeMutex_);
        if (out_.empty() && t - lastSent_ >= heartbeat_) {
            const Bytes beat = encodeFrame(FrameType::Heartbeat, {});
            out_.insert(out_.end(), beat.begin(), beat.end());
        }
    }
    // Closing: say goodbye if the socket takes it at once.
    const Bytes bye = encodeFrame(FrameType::Bye, {});
    std::lock_guard<std::mutex> lock(writeMutex_);
    (void)!::send(fd_, bye.data(), bye.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

// ---- Client ----

Client::Client(ClientOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>(options_)) {
    if (!isValidModuleName(options_.moduleName)) {
        throw std::invalid_argument("module name '" + options_.moduleName +
                                    "' is not 1..64 characters of A-Z a-z 0-9 _ . -");
    }
}

Client::~Client() {
    close();
}

void Client::connect() {
    if (impl_->thread_.joinable()) {
        throw HubError(HubError::Kind::Protocol, "connect() called twice");
    }
    impl_->stopping_ = false;
    {
        std::lock_guard<std::mutex> lock(impl_->mutex_);
        impl_->firstDone_ = false;
        impl_->firstError_.reset();
    }
    impl_->thread_ = std::thread([this] { impl_->run(); });
    std::unique_lock<std::mutex> lock(impl_->mutex_);
    impl_->changed_.wait(lock, [&] { return impl_->firstDone_; });
    if (impl_->firstError_) {
        const HubError error = *impl_->firstError_;
        lock.unlock();
        impl_->thread_.join();
        throw error;
    }
}

void Client::close() {
    if (!impl_->thread_.joinable())
        return;
    impl_->stopping_ = true;
    impl_->wake();
    impl_->thread_.join();
}

LinkState Client::linkState() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->state_;
}

ModuleId Client::id() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->id_;
}

std::string Client::reconnectToken() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->token_ == Token{} ? std::string() : hex(impl_->token_);
}

namespace {

SendStatus sendTo(Client::Impl& impl, const std::string& targetName, ModuleId targetId,
                  std::uint16_t major, std::uint16_t minor, std::vector<std::uint8_t> payload,
                  Delivery delivery) {
    Message m;
    m.major = major;
    m.minor = minor;
    m.targetName = targetName;
    m.targetId = targetId;
    m.routing = Routing::Unicast;
    m.delivery = delivery;
    m.payload = std::move(payload);
    bool timedOut = false;
    auto reply = impl.request(
        FrameType::Message,
        [&](std::uint32_t id) {
            return encode(MessageBody{id, m});
        },
        impl.options_.requestTimeout, &timedOut);
    if (!reply)
        return timedOut ? SendStatus::Timeout : SendStatus::NotConnected;
    {
        std::lock_guard<std::mutex> lock(impl.mutex_);
        ++impl.stats_.sent;
    }
    return decodeSendResult(reply->reply.body).status;
}

}  // namespace

SendStatus Client::send(const std::string& targetName, std::uint16_t major, std::uint16_t minor,
                        std::vector<std::uint8_t> payload, Delivery delivery) {
    if (!isValidModuleName(targetName))
        return SendStatus::NoSuchTarget;
    return sendTo(*impl_, targetName, kNoModule, major, minor, std::move(payload), delivery);
}

SendStatus Client::send(ModuleId targetId, std::uint16_t major, std::uint16_t minor,
                        std::vector<std::uint8_t> payload, Delivery delivery) {
    if (targetId == kNoModule)
        return SendStatus::NoSuchTarget;
    return sendTo(*impl_, "", targetId, major, minor, std::move(payload), delivery);
}

namespace {

bool fanOut(Client::Impl& impl, Routing routing, std::uint16_t major, std::uint16_t minor,
            std::vector<std::uint8_t> payload, Delivery delivery) {
    Message m;
    m.major = major;
    m.minor = minor;
    m.routing = routing;
    m.delivery = delivery;
    m.payload = std::move(payload);
    if (!impl.submit(encodeFrame(FrameType::Message, encode(MessageBody{0, m}))))
        return false;
    std::lock_guard<std::mutex> lock(impl.mutex_);
    ++impl.stats_.sent;
    return true;
}

}  // namespace

bool Client::publish(std::uint16_t major, std::uint16_t minor, std::vector<std::uint8_t> payload,
                     Delivery delivery) {
    return fanOut(*impl_, Routing::Publish, major, minor, std::move(payload), delivery);
}

bool Client::broadcast(std::uint16_t major, std::uint16_t minor, std::vector<std::uint8_t> payload,
                       Delivery delivery) {
    return fanOut(*impl_, Routing::Broadcast, major, minor, std::move(payload), delivery);
}

bool Client::subscribe(const Subscription& subscription) {
    {
        std::lock_guard<std::mutex> lock(impl_->mutex_);
        auto& subs = impl_->subscriptions_;
        if (std::find(subs.begin(), subs.end(), subscription) == subs.end()) {
            subs.push_back(subscription);
        }
    }
    auto reply = impl_->request(
        FrameType::Subscribe,
        [&](std::uint32_t id) {
            return encode(SubscribeBody{id, subscription});
        },
        options_.requestTimeout);
    return reply && reply->reply.type == FrameType::Ack;
}

bool Client::unsubscribe(const Subscription& subscription) {
    {
        std::lock_guard<std::mutex> lock(impl_->mutex_);
        auto& subs = impl_->subscriptions_;
        subs.erase(std::remove(subs.begin(), subs.end(), subscription), subs.end());
    }
    auto reply = impl_->request(
        FrameType::Unsubscribe,
        [&](std::uint32_t id) {
            return encode(SubscribeBody{id, subscription});
        },
        options_.requestTimeout);
    return reply && reply->reply.type == FrameType::Ack;
}

std::vector<Subscription> Client::subscriptions() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->subscriptions_;
}

bool Client::declareServices(std::vector<Service> services) {
    {
        std::lock_guard<std::mutex> lock(impl_->mutex_);
        impl_->services_ = services;
    }
    auto reply = impl_->request(
        FrameType::DeclareServices,
        [&](std::uint32_t id) {
            return encode(ServicesBody{id, services});
        },
        options_.requestTimeout);
    return reply && reply->reply.type == FrameType::Ack;
}

std::vector<ModuleInfo> Client::listModules() {
    bool timedOut = false;
    auto reply = impl_->request(
        FrameType::ListModules, [](std::uint32_t id) { return encode(AckBody{id}); },
        options_.requestTimeout, &timedOut);
    if (!reply) {
        throw HubError(timedOut ? HubError::Kind::Timeout : HubError::Kind::Closed,
                       timedOut ? "the hub did not answer the module list in time"
                                : "not connected to the hub");
    }
    return decodeModuleList(reply->reply.body).modules;
}

std::vector<ModuleInfo> Client::discover(std::uint16_t major, Service::Role role) {
    std::vector<ModuleInfo> found;
    for (ModuleInfo& m : listModules()) {
        if (std::any_of(m.services.begin(), m.services.end(),
                        [&](const Service& s) { return s.major == major && s.role == role; })) {
            found.push_back(std::move(m));
        }
    }
    return found;
}

nlohmann::json Client::hubStats() {
    bool timedOut = false;
    auto reply = impl_->request(
        FrameType::StatsRequest, [](std::uint32_t id) { return encode(AckBody{id}); },
        options_.requestTimeout, &timedOut);
    if (!reply) {
        throw HubError(timedOut ? HubError::Kind::Timeout : HubError::Kind::Closed,
                       timedOut ? "the hub did not answer the stats request in time"
                                : "not connected to the hub");
    }
    return nlohmann::json::parse(decodeStatsReply(reply->reply.body).json);
}

std::optional<Duration> Client::ping(const std::string& target, Duration timeout) {
    if (!target.empty() && !isValidModuleName(target))
        return std::nullopt;
    auto reply = impl_->request(
        FrameType::Ping,
        [&](std::uint32_t id) {
            return encode(PingBody{id, kNoModule, target});
        },
        timeout);
    if (!reply || reply->reply.type != FrameType::Pong)
        return std::nullopt;
    if (decodePong(reply->reply.body).status != PingStatus::Ok)
        return std::nullopt;
    return reply->answeredAt - reply->sentAt;
}

std::optional<Message> Client::receive(const Filter& filter, Duration timeout) {
    const TimePoint deadline = Impl::now() + timeout;
    std::unique_lock<std::mutex> lock(impl_->mutex_);
    while (true) {
        auto& inbox = impl_->inbox_;
        auto it = std::find_if(inbox.begin(), inbox.end(),
                               [&](const Message& m) { return filter.matches(m); });
        if (it != inbox.end()) {
            Message m = std::move(*it);
            inbox.erase(it);
            return m;
        }
        if (Impl::now() >= deadline)
            return std::nullopt;
        impl_->changed_.wait_until(
            lock, std::chrono::steady_clock::time_point(
                      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          deadline.time_since_epoch())));
    }
}

std::size_t Client::pending() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->inbox_.size();
}

int Client::eventFd() const {
    return impl_->eventFd_;
}

void Client::clearEvents() {
    std::uint64_t value = 0;
    (void)!::read(impl_->eventFd_, &value, sizeof value);
}

void Client::setLinkStateCallback(std::function<void(LinkState)> callback) {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    impl_->callback_ = std::move(callback);
}

ClientStats Client::stats() const {
    std::lock_guard<std::mutex> lock(impl_->mutex_);
    return impl_->stats_;
}

}  // namespace rosa::hub
