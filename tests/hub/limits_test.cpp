// The hub under floods and exhaustion (issue 11): no module can push another off the hub,
// every receiver's queues are held under a byte limit and their memory goes back, the hub
// neither spins nor floods its log when out of descriptors, and connections and failed
// handshakes are capped. Real sockets on 127.0.0.1:0; time-outs on a ManualClock.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "hub_test_util.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/protocol.h"
#include "rosa/hub/raw_peer.h"

namespace rosa::hub {

using namespace std::chrono_literals;
namespace {

using namespace testing;
using wire::FrameType;

// Counts the lines the hub logs while it is installed as the default logger.
class CountingSink : public spdlog::sinks::base_sink<std::mutex> {
  public:
    std::atomic<int> lines{0};

  protected:
    void sink_it_(const spdlog::details::log_msg&) override { ++lines; }
    void flush_() override {}
};

class LogCounter {
  public:
    LogCounter()
        : sink_(std::make_shared<CountingSink>()),
          previous_(spdlog::default_logger()),
          previousLevel_(spdlog::get_level()) {
        spdlog::set_default_logger(std::make_shared<spdlog::logger>("count", sink_));
        spdlog::set_level(spdlog::level::info);
    }
    ~LogCounter() {
        spdlog::set_default_logger(previous_);
        spdlog::set_level(previousLevel_);
    }
    int lines() const { return sink_->lines; }

  private:
    std::shared_ptr<CountingSink> sink_;
    std::shared_ptr<spdlog::logger> previous_;
    spdlog::level::level_enum previousLevel_;
};

const nlohmann::json* moduleStats(const nlohmann::json& stats, const std::string& name) {
    for (const auto& m : stats["per_module"]) {
        if (m["name"] == name)
            return &m;
    }
    return nullptr;
}

std::vector<std::uint8_t> frames(FrameType type, const std::vector<std::uint8_t>& body, int n) {
    const auto one = wire::encodeFrame(type, body);
    std::vector<std::uint8_t> all;
    all.reserve(one.size() * static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
        all.insert(all.end(), one.begin(), one.end());
    return all;
}

std::size_t residentBytes() {
    std::ifstream in("/proc/self/statm");
    std::size_t size = 0, resident = 0;
    in >> size >> resident;
    return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

// Two round trips through the hub's loop: every timer pass at the current clock has run.
void syncWithTheLoop(RawPeer& peer) {
    for (std::uint32_t i = 1; i <= 2; ++i) {
        peer.sendFrame(FrameType::Ping, wire::encode(wire::PingBody{1000 + i, kNoModule, ""}));
        while (auto frame = peer.readFrame(2s)) {
            if (frame->type == FrameType::Pong)
                break;
        }
    }
}

TEST(HubLimits, APingFloodAtAModuleLeavesItOnTheHub) {
    Server server(fastServerOptions());
    server.start();
    auto rover = connectClient(server.port(), "rosad");
    auto ground = connectClient(server.port(), "ground");
    RawPeer flooder({"127.0.0.1", server.port()});
    ASSERT_TRUE(flooder.authenticate(kSecret));
    ASSERT_NE(flooder.registerAs("flooder"), kNoModule);
    // More pings in one burst than the hub takes from a socket in one pass, sent while
    // this thread reads the answers.
    constexpr int kPings = 30000;
    std::thread sender([&] {
        try {
            flooder.sendBytes(frames(FrameType::Ping,
                                     wire::encode(wire::PingBody{7, kNoModule, "rosad"}), kPings));
        } catch (const std::runtime_error&) {
            // Dropped: the count of answers below says so.
        }
    });
    int busy = 0, answers = 0;
    while (answers < kPings) {
        auto frame = flooder.readFrame(2s);
        if (!frame)
            break;
        if (frame->type != FrameType::Pong)
            continue;
        ++answers;
        busy += wire::decodePong(frame->body).status == wire::PingStatus::Busy ? 1 : 0;
    }
    sender.join();
    EXPECT_EQ(answers, kPings) << "every ping got one answer";
    EXPECT_GT(busy, 0) << "the flooder was told its pings were not forwarded";
    EXPECT_GT(server.stats()["totals"]["pings_busy"].get<int>(), 0);
    // rosad never lost its link, and others still reach and ping it.
    EXPECT_EQ(rover->stats().reconnects, 0u);
    EXPECT_TRUE(rover->connected());
    EXPECT_TRUE(ground->ping("rosad", 2s)) << "another module's pings still go through";
    EXPECT_EQ(ground->send("rosad", msg::MobilityCommand, 1, Message::bytes("stop")),
              SendStatus::Queued);
    EXPECT_TRUE(rover->receive({}, 2s));
    EXPECT_EQ(rover->stats().reconnects, 0u);
}

TEST(HubLimits, PongsNobodyAskedForAreNotForwarded) {
    Server server(fastServerOptions());
    server.start();
    auto rover = connectClient(server.port(), "rosad");
    RawPeer flooder({"127.0.0.1", server.port()});
    ASSERT_TRUE(flooder.authenticate(kSecret));
    ASSERT_NE(flooder.registerAs("flooder"), kNoModule);
    flooder.sendBytes(frames(FrameType::Pong,
                             wire::encode(wire::PongBody{1, rover->id(), wire::PingStatus::Ok}),
                             30000));
    syncWithTheLoop(flooder);
    auto ground = connectClient(server.port(), "ground");
    EXPECT_TRUE(ground->ping("rosad", 2s));
    EXPECT_EQ(rover->stats().reconnects, 0u);
    EXPECT_TRUE(rover->connected());
}

TEST(HubLimits, AReceiversQueuesStayUnderItsByteLimit) {
    ServerOptions options = fastServerOptions();
    options.receiverByteLimit = 4u << 20;
    options.maxPayloadBytes = 2u << 20;  // a receiver holds at least one largest message
    options.writeTimeout = 30s;
    options.peerTimeout = 30s;
    Server server(options);
    server.start();
    const Endpoint endpoint{"127.0.0.1", server.port()};
    RawPeer stalled(endpoint, 4096);
    ASSERT_TRUE(stalled.authenticate(kSecret));
    ASSERT_NE(stalled.registerAs("stalled"), kNoModule);
    ASSERT_TRUE(stalled.subscribe({msg::Localization, std::nullopt, ""}));
    // From here on it never reads.

    RawPeer tracker(endpoint);
    ASSERT_TRUE(tracker.authenticate(kSecret));
    ASSERT_NE(tracker.registerAs("tracker"), kNoModule);
    // 2000 distinct minors of 16 KiB: 32 MiB of latest-only messages, one slot each.
    const std::vector<std::uint8_t> payload(16 * 1024, 0x5A);
    for (std::uint16_t minor = 0; minor < 2000; ++minor) {
        tracker.sendFrame(FrameType::Message,
                          wire::encode(wire::MessageBody{
                              0, Message{msg::Localization, minor, "", 0, "", 0, Routing::Publish,
                                         Delivery::LatestOnly, payload}}));
    }
    syncWithTheLoop(tracker);
    auto stats = server.stats();
    const nlohmann::json* s = moduleStats(stats, "stalled");
    ASSERT_NE(s, nullptr);
    EXPECT_LE((*s)["charged_bytes"].get<std::size_t>(), options.receiverByteLimit);
    EXPECT_LE((*s)["pending_bytes"].get<std::size_t>(), options.receiverByteLimit);
    EXPECT_GT(stats["totals"]["dropped_over_byte_limit"].get<int>(), 1000);

    // Commands still get in (latest-only messages make room) until reliable bytes fill it;
    // then the sender is told, and the receiver stays registered.
    auto ground = connectClient(server.port(), "ground");
    const std::vector<std::uint8_t> big(1u << 20, 0x11);
    EXPECT_EQ(ground->send("stalled", msg::MarkerCommand, 0, big), SendStatus::Queued);
    SendStatus last = SendStatus::Queued;
    int queued = 1;
    for (int i = 0; i < 10 && last == SendStatus::Queued; ++i) {
        last = ground->send("stalled", msg::MarkerCommand, 0, big);
        queued += last == SendStatus::Queued ? 1 : 0;
    }
    EXPECT_EQ(last, SendStatus::QueueFull) << "the byte limit covers the reliable queue";
    EXPECT_LT(queued, 5);
    stats = server.stats();
    s = moduleStats(stats, "stalled");
    ASSERT_NE(s, nullptr);
    EXPECT_LE((*s)["charged_bytes"].get<std::size_t>(), options.receiverByteLimit);
}

TEST(HubLimits, TheMemoryOfAGoneReceiversQueuesIsReturned) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "the sanitizer's allocator holds freed memory in quarantine";
#endif
    ServerOptions options = fastServerOptions();
    options.receiverByteLimit = 96u << 20;
    options.writeTimeout = 30s;
    options.peerTimeout = 30s;
    Server server(options);
    server.start();
    const Endpoint endpoint{"127.0.0.1", server.port()};
    RawPeer tracker(endpoint);
    ASSERT_TRUE(tracker.authenticate(kSecret));
    ASSERT_NE(tracker.registerAs("tracker"), kNoModule);
    auto stalled = std::make_unique<RawPeer>(endpoint, 4096);
    ASSERT_TRUE(stalled->authenticate(kSecret));
    ASSERT_NE(stalled->registerAs("stalled"), kNoModule);
    ASSERT_TRUE(stalled->subscribe({msg::Localization, std::nullopt, ""}));
    syncWithTheLoop(tracker);
    const std::size_t before = residentBytes();
    // 64 MiB in small frames, each its own allocation in the hub.
    const std::vector<std::uint8_t> payload(4 * 1024, 0x5A);
    for (int minor = 0; minor < 16384; ++minor) {
        tracker.sendFrame(
            FrameType::Message,
            wire::encode(wire::MessageBody{
                0, Message{msg::Localization, static_cast<std::uint16_t>(minor), "", 0, "", 0,
                           Routing::Publish, Delivery::LatestOnly, payload}}));
    }
    syncWithTheLoop(tracker);
    const std::size_t full = residentBytes();
    ASSERT_GT(full, before + (48u << 20)) << "the hub did hold the messages";
    stalled.reset();
    ASSERT_TRUE(eventually([&] { return server.stats()["modules"] == 1; }));
    EXPECT_TRUE(eventually([&] { return residentBytes() < before + (16u << 20); }, 5s))
        << "resident " << (residentBytes() >> 20) << " MiB, before " << (before >> 20) << " MiB";
}

// Reads exactly `size` bytes from `fd` within `timeout` (a child that hung fails the test).
bool readWithin(int fd, void* data, std::size_t size, Duration timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto* out = static_cast<char*>(data);
    std::size_t done = 0;
    while (done < size) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                              deadline - std::chrono::steady_clock::now())
                              .count();
        pollfd p{fd, POLLIN, 0};
        if (left <= 0 || poll(&p, 1, static_cast<int>(left)) <= 0)
            return false;
        const ssize_t n = ::read(fd, out + done, size - done);
        if (n <= 0)
            return false;
        done += static_cast<std::size_t>(n);
    }
    return true;
}

TEST(HubLimits, OutOfDescriptorsTheHubPausesAcceptsInsteadOfSpinning) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "the sanitizer runtime needs descriptors of its own (it checks memory "
                    "through a pipe), so it cannot run out of them";
#endif
    // The hub runs in a child whose descriptor limit is then used up; the parent
    // connects (the kernel queues it in the backlog) and the child reports its CPU time
    // and log lines over one second, then frees descriptors so the hub accepts again.
    int toChild[2], toParent[2];
    ASSERT_EQ(pipe(toChild), 0);
    ASSERT_EQ(pipe(toParent), 0);
    const pid_t child = fork();
    if (child == 0) {
        LogCounter log;
        Server server(fastServerOptions());
        server.start();
        const std::uint16_t port = server.port();
        std::vector<int> junk;
        rlimit limit{};
        getrlimit(RLIMIT_NOFILE, &limit);
        limit.rlim_cur = 64;
        if (setrlimit(RLIMIT_NOFILE, &limit) != 0)
            _exit(2);
        for (int fd; (fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC)) >= 0;)
            junk.push_back(fd);
        if (::write(toParent[1], &port, sizeof port) != sizeof port)
            _exit(3);
        char go = 0;
        if (::read(toChild[0], &go, 1) != 1)
            _exit(4);
        // Measuring a rate needs an interval: this is the one sleep, in the child.
        rusage start{}, end{};
        getrusage(RUSAGE_SELF, &start);
        const int linesBefore = log.lines();
        std::this_thread::sleep_for(1s);
        getrusage(RUSAGE_SELF, &end);
        const auto micros = [](const timeval& a) {
            return static_cast<long long>(a.tv_sec) * 1000000 + a.tv_usec;
        };
        const long long report[2] = {micros(end.ru_utime) + micros(end.ru_stime) -
                                         micros(start.ru_utime) - micros(start.ru_stime),
                                     log.lines() - linesBefore};
        for (int fd : junk)
            ::close(fd);
        if (::write(toParent[1], report, sizeof report) != sizeof report)
            _exit(5);
        if (::read(toChild[0], &go, 1) != 1)
            _exit(6);
        server.stop();
        _exit(0);
    }
    std::uint16_t port = 0;
    ASSERT_TRUE(readWithin(toParent[0], &port, sizeof port, 10s));
    RawPeer waiting({"127.0.0.1", port});
    const char go = 1;
    ASSERT_EQ(::write(toChild[1], &go, 1), 1);
    long long report[2] = {0, 0};
    ASSERT_TRUE(readWithin(toParent[0], report, sizeof report, 10s)) << "the child hung";
    EXPECT_LT(report[0], 300000) << "CPU microseconds in one second without descriptors";
    EXPECT_LE(report[1], 6) << "log lines in one second without descriptors";
    // With descriptors back, the waiting connection is accepted and served.
    EXPECT_TRUE(waiting.authenticate(kSecret));
    ASSERT_EQ(::write(toChild[1], &go, 1), 1);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    for (int fd : {toChild[0], toChild[1], toParent[0], toParent[1]})
        ::close(fd);
}

TEST(HubLimits, ConnectionsBeyondTheCapAreClosedAtOnce) {
    ServerOptions options = fastServerOptions();
    options.maxConnections = 4;
    options.handshakeTimeout = 30s;
    Server server(options);
    server.start();
    const Endpoint endpoint{"127.0.0.1", server.port()};
    std::vector<std::unique_ptr<RawPeer>> idle;
    for (int i = 0; i < 4; ++i)
        idle.push_back(std::make_unique<RawPeer>(endpoint));
    ASSERT_TRUE(eventually([&] { return server.stats()["connections"] == 4; }));
    RawPeer fifth(endpoint);
    EXPECT_TRUE(fifth.waitClosed(2s)) << "the fifth connection was not closed";
    EXPECT_EQ(server.stats()["refusals"]["connection_cap"], 1);
    idle.pop_back();
    ASSERT_TRUE(eventually([&] { return server.stats()["connections"] == 3; }));
    EXPECT_TRUE(connectClient(server.port(), "rosad")->connected());
}

TEST(HubLimits, FailedHandshakesFromOneAddressAreRateLimited) {
    ManualClock clock;
    ServerOptions options = fastServerOptions();
    options.clock = &clock;
    options.failedHandshakeBurst = 5;
    options.failedHandshakeRefill = 1s;
    LogCounter log;
    Server server(options);
    server.start();
    const Endpoint endpoint{"127.0.0.1", server.port()};
    auto attempt = [&](const std::string& secret) {
        try {
            RawPeer peer(endpoint);
            return peer.authenticate(secret);
        } catch (const std::runtime_error&) {
            return false;  // closed before the handshake
        }
    };
    constexpr int kAttempts = 60;
    const int linesBefore = log.lines();
    for (int i = 0; i < kAttempts; ++i)
        EXPECT_FALSE(attempt("wrong-secret-0123456789"));
    ASSERT_TRUE(
        eventually([&] { return server.stats()["refusals"]["rate_limited"] == kAttempts - 5; }));
    EXPECT_EQ(server.stats()["refusals"]["wrong_secret"], 5) << "only the burst was tried";
    // A few lines per kind, not three per attempt.
    EXPECT_LE(log.lines() - linesBefore, 50);
    EXPECT_GT(server.stats()["log_lines_suppressed"].get<int>(), 0);
    // The cost: the right secret from that address waits for the budget to refill too.
    EXPECT_FALSE(attempt(kSecret));
    clock.advance(1s);
    // Retried on real time only: under a loaded CI machine one handshake can miss its
    // client-side time-out; a right secret never costs budget, so a retry proves nothing
    // less.
    EXPECT_TRUE(eventually([&] { return attempt(kSecret); }));
}

TEST(HubClock, TheHandshakeDeadlineAndTheReclaimWindowRunOnTheInjectedClock) {
    ManualClock clock;
    ServerOptions options = fastServerOptions();
    options.clock = &clock;
    options.handshakeTimeout = 3s;
    options.peerTimeout = 1h;
    options.heartbeatInterval = 1h;
    options.reclaimWindow = 60s;
    Server server(options);
    server.start();
    const Endpoint endpoint{"127.0.0.1", server.port()};
    RawPeer observer(endpoint);
    ASSERT_TRUE(observer.authenticate(kSecret));
    ASSERT_NE(observer.registerAs("observer"), kNoModule);

    RawPeer silent(endpoint);  // connects, never says hello
    ASSERT_TRUE(eventually([&] { return server.stats()["connections"] == 2; }));
    clock.advance(2900ms);
    syncWithTheLoop(observer);
    EXPECT_EQ(server.stats()["refusals"]["handshake_deadline"], 0);
    clock.advance(200ms);
    EXPECT_TRUE(silent.waitClosed(2s));
    EXPECT_EQ(server.stats()["refusals"]["handshake_deadline"], 1);

    {
        RawPeer leaving(endpoint);
        ASSERT_TRUE(leaving.authenticate(kSecret));
        ASSERT_NE(leaving.registerAs("rosad"), kNoModule);
    }
    ASSERT_TRUE(eventually([&] { return server.stats()["reserved_ids"] == 1; }));
    clock.advance(59s);
    syncWithTheLoop(observer);
    EXPECT_EQ(server.stats()["reserved_ids"], 1) << "the ID is still kept for its token";
    clock.advance(2s);
    syncWithTheLoop(observer);
    EXPECT_EQ(server.stats()["reserved_ids"], 0) << "the reclaim window has passed";
}

}  // namespace
}  // namespace rosa::hub
