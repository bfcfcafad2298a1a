// The hub's routing core without sockets or threads: bytes in, bytes out, time from a
// ManualClock. Deadlines and the reclaim window are shown to the nanosecond, with no sleep.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "rosa/hub/protocol.h"
#include "rosa/hub/routing_core.h"

namespace rosa::hub {
namespace {

using namespace std::chrono_literals;
using wire::Frame;
using wire::FrameType;

const std::string kSecret = "core-test-secret-0123456789";

ServerOptions coreOptions() {
    ServerOptions o;
    o.secret = kSecret;
    o.handshakeTimeout = 3s;
    o.peerTimeout = 10s;
    o.heartbeatInterval = 2s;
    o.reclaimWindow = 60s;
    return o;
}

// One connection to the core, spoken to frame by frame.
class CorePeer {
  public:
    CorePeer(RoutingCore& core, RoutingCore::Handle handle, ManualClock& clock)
        : core_(core), handle_(handle), clock_(clock) {}
    bool open() { return core_.open(handle_, "127.0.0.1:" + std::to_string(handle_), now()); }
    void send(const std::vector<std::uint8_t>& frame) {
        core_.received(handle_, frame.data(), frame.size(), now());
    }
    // Part of a frame: the first `bytes` of it (a client that stops mid-frame).
    void sendPart(const std::vector<std::uint8_t>& frame, std::size_t bytes) {
        core_.received(handle_, frame.data(), std::min(bytes, frame.size()), now());
    }
    // Everything the core has for this connection, as written to a socket that takes all.
    std::vector<Frame> take() {
        std::vector<RoutingCore::Span> spans;
        while (true) {
            core_.pendingOutput(handle_, spans);
            if (spans.empty())
                break;
            std::size_t total = 0;
            for (const auto& s : spans) {
                decoder_.feed(s.data, s.size);
                total += s.size;
            }
            core_.written(handle_, total, now());
        }
        std::vector<Frame> frames;
        while (auto f = decoder_.next())
            frames.push_back(std::move(*f));
        return frames;
    }
    bool authenticate() {
        wire::ClientHandshake handshake(kSecret, wire::randomArray<wire::kNonceBytes>());
        send(handshake.hello());
        for (int round = 0; round < 4; ++round) {
            for (const Frame& f : take()) {
                for (const auto& reply : handshake.onFrame(f))
                    send(reply);
            }
        }
        return handshake.verdict() == wire::ClientHandshake::Verdict::Accepted;
    }
    std::optional<wire::RegisteredBody> registerAs(const std::string& name,
                                                   ModuleId reclaim = kNoModule,
                                                   wire::Token token = {}) {
        send(wire::encodeFrame(FrameType::Register,
                               wire::encode(wire::RegisterBody{1, name, reclaim, token})));
        for (const Frame& f : take()) {
            if (f.type == FrameType::Registered)
                return wire::decodeRegistered(f.body);
        }
        return std::nullopt;
    }
    TimePoint now() const { return clock_.now(); }

  private:
    RoutingCore& core_;
    RoutingCore::Handle handle_;
    ManualClock& clock_;
    wire::FrameDecoder decoder_{0xFFFFFFFFu};
};

std::vector<std::uint8_t> messageFrame(const Message& m, std::uint32_t requestId = 0) {
    return wire::encodeFrame(FrameType::Message, wire::encode(wire::MessageBody{requestId, m}));
}

bool contains(const std::vector<RoutingCore::Handle>& handles, RoutingCore::Handle h) {
    return std::find(handles.begin(), handles.end(), h) != handles.end();
}

// The Error frames among `frames`.
std::vector<wire::ErrorBody> errorsIn(const std::vector<Frame>& frames) {
    std::vector<wire::ErrorBody> errors;
    for (const Frame& f : frames) {
        if (f.type == FrameType::Error)
            errors.push_back(wire::decodeError(f.body));
    }
    return errors;
}

TEST(HubRoutingCore, AConnectionThatDoesNotRegisterIsClosedAtTheHandshakeDeadline) {
    ManualClock clock;
    RoutingCore core(coreOptions(), clock.now());
    CorePeer peer(core, 5, clock);
    ASSERT_TRUE(peer.open());
    ASSERT_TRUE(peer.authenticate());  // authenticated, but it never registers
    clock.advance(3s);
    core.tick(clock.now());
    EXPECT_TRUE(core.takeClosed(clock.now()).empty()) << "3 s is not past the deadline";
    clock.advance(1ns);
    core.tick(clock.now());
    EXPECT_EQ(core.takeClosed(clock.now()), std::vector<RoutingCore::Handle>{5});
    EXPECT_EQ(core.stats(clock.now())["refusals"]["handshake_deadline"], 1);
}

TEST(HubRoutingCore, ASilentModuleIsDroppedAfterThePeerTimeoutAndHeartbeatsAreSent) {
    ManualClock clock;
    RoutingCore core(coreOptions(), clock.now());
    CorePeer peer(core, 3, clock);
    ASSERT_TRUE(peer.open());
    ASSERT_TRUE(peer.authenticate());
    ASSERT_TRUE(peer.registerAs("rosad"));
    clock.advance(2s);
    core.tick(clock.now());
    const auto frames = peer.take();
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].type, FrameType::Heartbeat) << "the hub speaks on an idle link";
    clock.advance(8s);
    core.tick(clock.now());
    EXPECT_TRUE(core.takeClosed(clock.now()).empty()) << "10 s of silence is the limit";
    clock.advance(1ms);
    core.tick(clock.now());
    EXPECT_EQ(core.takeClosed(clock.now()), std::vector<RoutingCore::Handle>{3});
    EXPECT_EQ(core.stats(clock.now())["refusals"]["silent_dropped"], 1);
}

TEST(HubRoutingCore, AGoneModulesIdIsKeptForItsTokenForTheReclaimWindow) {
    ManualClock clock;
    RoutingCore core(coreOptions(), clock.now());
    CorePeer first(core, 1, clock);
    ASSERT_TRUE(first.open());
    ASSERT_TRUE(first.authenticate());
    const auto registered = first.registerAs("rosad");
    ASSERT_TRUE(registered);
    core.failed(1, "link lost");
    ASSERT_EQ(core.takeClosed(clock.now()).size(), 1u);
    EXPECT_EQ(core.stats(clock.now())["reserved_ids"], 1);

    // 59 s later another module does not get the ID, the module with its token does.
    clock.advance(59s);
    core.tick(clock.now());
    CorePeer other(core, 2, clock);
    ASSERT_TRUE(other.open());
    ASSERT_TRUE(other.authenticate());
    const auto otherId = other.registerAs("ground");
    ASSERT_TRUE(otherId);
    EXPECT_NE(otherId->id, registered->id);
    CorePeer back(core, 4, clock);
    ASSERT_TRUE(back.open());
    ASSERT_TRUE(back.authenticate());
    const auto again = back.registerAs("rosad", registered->id, registered->token);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->id, registered->id);

    // Gone again; after 60 s the reservation lapses.
    core.failed(4, "link lost");
    ASSERT_EQ(core.takeClosed(clock.now()).size(), 1u);
    clock.advance(59s);
    core.tick(clock.now());
    EXPECT_EQ(core.stats(clock.now())["reserved_ids"], 1);
    clock.advance(1s);
    core.tick(clock.now());
    EXPECT_EQ(core.stats(clock.now())["reserved_ids"], 0);
}

// Issue 22: a module claiming the free ID 0xFFFFFFFE (a hub restart adopts the IDs modules
// bring back) made later IDs wrap, and a newcomer got ID 0, "none", unreachable.
TEST(HubRoutingCore, IdsStayUniqueAndNeverZeroAfterAModuleClaimsTheTopOfTheRange) {
    ManualClock clock;
    RoutingCore core(coreOptions(), clock.now());
    std::vector<std::unique_ptr<CorePeer>> peers;
    auto join = [&](const std::string& name, ModuleId reclaim = kNoModule) {
        wire::Token token{};
        if (reclaim != kNoModule)
            token.fill(0x42);
        peers.push_back(
            std::make_unique<CorePeer>(core, static_cast<int>(peers.size()) + 1, clock));
        EXPECT_TRUE(peers.back()->open());
        EXPECT_TRUE(peers.back()->authenticate());
        const auto registered = peers.back()->registerAs(name, reclaim, token);
        EXPECT_TRUE(registered) << name;
        return registered ? registered->id : kNoModule;
    };
    EXPECT_EQ(join("first"), 1u);
    EXPECT_EQ(join("claimer", 0xFFFFFFFEu), 0xFFFFFFFEu) << "an ID unknown to the hub is adopted";
    std::vector<ModuleId> ids{1u, 0xFFFFFFFEu};
    for (const char* name : {"second", "third", "fourth"})
        ids.push_back(join(name));
    EXPECT_EQ(ids[2], 0xFFFFFFFFu);
    EXPECT_EQ(ids[3], 2u) << "past the top IDs wrap to 1, skipping the live ID 1";
    EXPECT_EQ(ids[4], 3u);
    std::vector<ModuleId> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "IDs unique";
    EXPECT_EQ(std::count(ids.begin(), ids.end(), kNoModule), 0);

    // Every newcomer is reachable by its ID.
    for (std::size_t i = 2; i < peers.size(); ++i) {
        Message m;
        m.major = 300;
        m.targetId = ids[i];
        m.payload = Message::bytes("hello " + std::to_string(i));
        peers[0]->send(messageFrame(m, 7));
        bool queued = false;
        for (const Frame& f : peers[0]->take()) {
            if (f.type == FrameType::SendResult)
                queued = wire::decodeSendResult(f.body).status == SendStatus::Queued;
        }
        EXPECT_TRUE(queued) << "ID " << ids[i];
        bool got = false;
        for (const Frame& f : peers[i]->take())
            got = got || f.type == FrameType::Message;
        EXPECT_TRUE(got) << "ID " << ids[i];
    }
}

ServerOptions budgetOptions() {
    ServerOptions o = coreOptions();
    o.maxConnections = 64;
    o.maxPayloadBytes = 1u << 20;
    o.receiverByteLimit = 4u << 20;
    o.memoryBudget = 8u << 20;
    o.writeTimeout = 1h;
    o.peerTimeout = 1h;
    o.handshakeTimeout = 1h;
    o.frameTimeout = 1h;
    return o;
}

// Issue 22: 200 half-sent 8 MiB frames held 1.65 GB for ever. Here (at a smaller scale:
// 40 modules each half-way through a 1 MiB frame, 20 MiB against an 8 MiB budget) the
// hub stays within its budget, the largest consumer goes first and is told why.
TEST(HubMemoryBudget, HalfSentFramesAreShedLargestFirstAndTheTotalStaysUnderTheBudget) {
    ManualClock clock;
    const ServerOptions options = budgetOptions();
    RoutingCore core(options, clock.now());
    std::vector<std::unique_ptr<CorePeer>> peers;
    for (int i = 0; i < 41; ++i) {
        peers.push_back(std::make_unique<CorePeer>(core, i + 1, clock));
        ASSERT_TRUE(peers.back()->open());
        ASSERT_TRUE(peers.back()->authenticate());
        ASSERT_TRUE(peers.back()->registerAs("m" + std::to_string(i)));
    }
    Message big;
    big.major = 300;
    big.targetName = "m0";
    big.payload.assign(1000 * 1000, 0x33);
    const auto frame = messageFrame(big);
    // Peer 1 holds the most: 900 kB of its frame; the others 500 kB each.
    peers[1]->sendPart(frame, 900 * 1000);
    std::vector<RoutingCore::Handle> closed;
    std::size_t maxHeld = 0;
    for (int i = 2; i < 41; ++i) {
        peers[static_cast<std::size_t>(i)]->sendPart(frame, 500 * 1000);
        const auto stats = core.stats(clock.now());
        maxHeld = std::max(maxHeld, stats["memory"]["held_bytes"].get<std::size_t>());
        for (auto h : core.takeClosed(clock.now()))
            closed.push_back(h);
    }
    const auto stats = core.stats(clock.now());
    EXPECT_LE(maxHeld, options.memoryBudget);
    EXPECT_GT(stats["memory"]["connections_shed"].get<int>(), 20) << stats["memory"].dump();
    EXPECT_EQ(stats["memory"]["budget_bytes"], options.memoryBudget);
    EXPECT_GT(stats["memory"]["peak_bytes"].get<std::size_t>(), options.memoryBudget / 2);
    // The largest went first: peer 1 was told and is closing before any 500 kB one.
    const auto told = errorsIn(peers[1]->take());
    ASSERT_EQ(told.size(), 1u);
    EXPECT_EQ(told[0].code, wire::ErrorCode::TooManyRequests);
    EXPECT_NE(told[0].text.find("memory budget"), std::string::npos) << told[0].text;
    const auto afterTold = core.takeClosed(clock.now());
    closed.insert(closed.end(), afterTold.begin(), afterTold.end());
    ASSERT_FALSE(closed.empty());
    EXPECT_EQ(closed.front(), 2) << "peer 1 (handle 2), the largest, is shed first";
    EXPECT_FALSE(contains(closed, 1)) << "m0 held nothing and stays";
    // What is left is within the budget, and a healthy module still gets its messages.
    EXPECT_LE(core.stats(clock.now())["memory"]["held_bytes"].get<std::size_t>(),
              options.memoryBudget);
    Message small;
    small.major = 300;
    small.targetName = "m0";
    small.payload = Message::bytes("still here");
    peers[40]->send(messageFrame(small));  // peer 40 (500 kB held) may have been shed
    CorePeer late(core, 100, clock);
    ASSERT_TRUE(late.open());
    ASSERT_TRUE(late.authenticate());
    ASSERT_TRUE(late.registerAs("late"));
    late.send(messageFrame(small, 9));
    bool got = false;
    for (const Frame& f : peers[0]->take())
        got = got || (f.type == FrameType::Message &&
                      wire::decodeMessage(f.body).message.payloadText() == "still here");
    EXPECT_TRUE(got);
}

// Issue 22: 20 slow readers held 1.37 GB (64 MiB each). Here 20 receivers that never read,
// each sent its own latest-only stream (4 MiB each would be 80 MiB): the hub drops their
// queued latest-only frames, largest first, to stay in its 8 MiB budget, and keeps them.
TEST(HubMemoryBudget, SlowReadersLoseTheirLatestOnlyFramesFirstAndStayConnected) {
    ManualClock clock;
    const ServerOptions options = budgetOptions();
    RoutingCore core(options, clock.now());
    CorePeer camera(core, 1, clock);
    ASSERT_TRUE(camera.open());
    ASSERT_TRUE(camera.authenticate());
    ASSERT_TRUE(camera.registerAs("camera"));
    std::vector<std::unique_ptr<CorePeer>> readers;
    for (int i = 0; i < 20; ++i) {
        readers.push_back(std::make_unique<CorePeer>(core, i + 2, clock));
        ASSERT_TRUE(readers.back()->open());
        ASSERT_TRUE(readers.back()->authenticate());
        ASSERT_TRUE(readers.back()->registerAs("viewer" + std::to_string(i)));
    }
    std::size_t maxHeld = 0;
    Message m;
    m.major = 400;
    m.delivery = Delivery::LatestOnly;
    m.payload.assign(64 * 1024, 0x44);
    for (std::uint16_t minor = 0; minor < 64; ++minor) {
        m.minor = minor;
        for (int i = 0; i < 20; ++i) {
            m.targetName = "viewer" + std::to_string(i);
            camera.send(messageFrame(m));
            maxHeld = std::max(maxHeld,
                               core.stats(clock.now())["memory"]["held_bytes"].get<std::size_t>());
        }
    }
    const auto stats = core.stats(clock.now());
    EXPECT_LE(maxHeld, options.memoryBudget);
    EXPECT_GT(stats["memory"]["dropped_latest_only"].get<int>(), 500) << stats["memory"].dump();
    EXPECT_EQ(stats["memory"]["connections_shed"], 0);
    EXPECT_EQ(stats["modules"], 21) << "latest-only drops sufficed: every viewer stays";
    EXPECT_TRUE(core.takeClosed(clock.now()).empty());
    // A viewer that reads now gets the newest frames.
    bool newest = false;
    for (const Frame& f : readers[19]->take()) {
        if (f.type == FrameType::Message)
            newest = newest || wire::decodeMessage(f.body).message.minor == 63;
    }
    EXPECT_TRUE(newest);
}

// Issue 22: a frame trickled a byte at a time kept the peer "heard from" and its memory
// held for ever. A frame begun must be whole within frameTimeout, on the injected clock.
TEST(HubRoutingCore, AFrameLeftUnfinishedIsClosedAtTheFrameDeadlineEvenIfBytesTrickleIn) {
    ManualClock clock;
    ServerOptions options = coreOptions();
    options.frameTimeout = 5s;
    options.peerTimeout = 1h;  // only the frame deadline can close it here
    options.writeTimeout = 1h;
    RoutingCore core2(options, clock.now());
    CorePeer trickler(core2, 8, clock);
    ASSERT_TRUE(trickler.open());
    ASSERT_TRUE(trickler.authenticate());
    ASSERT_TRUE(trickler.registerAs("trickler"));
    trickler.take();
    Message m;
    m.major = 300;
    m.targetName = "trickler";
    m.payload.assign(4096, 0x55);
    const auto frame = messageFrame(m);
    trickler.send(frame);  // whole: no deadline
    clock.advance(30s);
    core2.tick(clock.now());
    EXPECT_TRUE(core2.takeClosed(clock.now()).empty()) << "between frames nothing is owed";
    // Then a frame that arrives one byte a second.
    for (std::size_t i = 0; i < 5; ++i) {
        core2.received(8, frame.data() + i, 1, clock.now());
        clock.advance(1s);
        core2.tick(clock.now());
        EXPECT_TRUE(core2.takeClosed(clock.now()).empty()) << i;
    }
    EXPECT_GT(core2.stats(clock.now())["per_module"][0]["input_bytes"].get<std::size_t>(), 0u);
    core2.received(8, frame.data() + 5, 1, clock.now());
    clock.advance(1ns);  // 5 s + 1 ns since the first byte
    core2.tick(clock.now());
    const auto told = errorsIn(trickler.take());
    ASSERT_EQ(told.size(), 1u);
    EXPECT_EQ(told[0].code, wire::ErrorCode::BadRequest);
    EXPECT_EQ(told[0].text, "a frame was left unfinished for more than 5 s");
    EXPECT_EQ(core2.takeClosed(clock.now()), std::vector<RoutingCore::Handle>{8});
    const auto stats = core2.stats(clock.now());
    EXPECT_EQ(stats["refusals"]["frame_deadline"], 1);
    EXPECT_EQ(stats["memory"]["input_bytes"], 0) << "its input memory went back";
}

// Issue 22: 9 modules declaring 8 MB of service descriptions each made every ListModules
// answer (72 MB) too big for its caller's queue: "control queue full", dropped.
TEST(HubRoutingCore, ServiceDeclarationsAreBoundedSoTheModuleListAlwaysReachesItsCaller) {
    ManualClock clock;
    ServerOptions options = coreOptions();
    RoutingCore core(options, clock.now());
    std::vector<std::unique_ptr<CorePeer>> modules;
    const std::vector<Service> huge(
        128, Service{200, 0, Service::Role::Provides, std::string(65000, 'd')});
    const std::vector<Service> fullest(
        wire::kMaxServices, Service{200, 1, Service::Role::Accepts,
                                    std::string(wire::kMaxServiceDescriptionBytes, 'x')});
    for (int i = 0; i < 9; ++i) {
        modules.push_back(std::make_unique<CorePeer>(core, i + 1, clock));
        ASSERT_TRUE(modules.back()->open());
        ASSERT_TRUE(modules.back()->authenticate());
        ASSERT_TRUE(modules.back()->registerAs("big" + std::to_string(i)));
        modules.back()->send(wire::encodeFrame(FrameType::DeclareServices,
                                               wire::encode(wire::ServicesBody{5, fullest})));
        auto frames = modules.back()->take();
        ASSERT_EQ(frames.size(), 1u);
        EXPECT_EQ(frames[0].type, FrameType::Ack) << "the largest declaration allowed";
        modules.back()->send(wire::encodeFrame(FrameType::DeclareServices,
                                               wire::encode(wire::ServicesBody{6, huge})));
        const auto errors = errorsIn(modules.back()->take());
        ASSERT_EQ(errors.size(), 1u);
        EXPECT_EQ(errors[0].requestId, 6u);
        EXPECT_EQ(errors[0].code, wire::ErrorCode::BadRequest);
        EXPECT_NE(errors[0].text.find("at most 32"), std::string::npos) << errors[0].text;
    }
    // One description over the bound is refused too, naming it.
    auto oneLong = fullest;
    oneLong.resize(3);
    oneLong[2].description.assign(wire::kMaxServiceDescriptionBytes + 1, 'y');
    modules[0]->send(wire::encodeFrame(FrameType::DeclareServices,
                                       wire::encode(wire::ServicesBody{8, oneLong})));
    const auto errors = errorsIn(modules[0]->take());
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_NE(errors[0].text.find("service 2's description is 256 bytes"), std::string::npos)
        << errors[0].text;

    CorePeer lister(core, 20, clock);
    ASSERT_TRUE(lister.open());
    ASSERT_TRUE(lister.authenticate());
    ASSERT_TRUE(lister.registerAs("lister"));
    for (std::uint32_t round = 0; round < 3; ++round) {
        lister.send(wire::encodeFrame(FrameType::ListModules, wire::encode(wire::AckBody{round})));
        const auto frames = lister.take();
        ASSERT_EQ(frames.size(), 1u);
        ASSERT_EQ(frames[0].type, FrameType::ModuleList);
        const auto list = wire::decodeModuleList(frames[0].body);
        ASSERT_EQ(list.modules.size(), 10u);
        EXPECT_EQ(list.modules[0].services, fullest) << "the declaration kept is the last good one";
    }
    EXPECT_TRUE(core.takeClosed(clock.now()).empty()) << "no one dropped";
}

// Every option is checked as the hub uses it: durations in nanoseconds (0 after a
// 1e-300 s conversion), counts that would wrap or disable a rule.
TEST(HubOptions, ValuesThatWouldDefeatARuleAreRefusedNamingTheOption) {
    auto refused = [](const std::function<void(ServerOptions&)>& change) -> std::string {
        ServerOptions o = coreOptions();
        change(o);
        try {
            validateOptions(o);
        } catch (const std::invalid_argument& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_EQ(refused([](ServerOptions&) {}), "");
    EXPECT_NE(refused([](ServerOptions& o) {
                  o.handshakeTimeout = Duration::zero();
              }).find("handshakeTimeout"),
              std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) { o.peerTimeout = -1s; }).find("peerTimeout"),
              std::string::npos);
    EXPECT_NE(
        refused([](ServerOptions& o) { o.writeTimeout = Duration::max(); }).find("writeTimeout"),
        std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) { o.frameTimeout = 25h; }).find("frameTimeout"),
              std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) { o.heartbeatInterval = 999us; }).find("heartbeat"),
              std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) { o.reclaimWindow = 0ns; }).find("reclaimWindow"),
              std::string::npos);
    // maxPayloadBytes + 1024 (the decoder's limit) would wrap a uint32.
    EXPECT_NE(
        refused([](ServerOptions& o) { o.maxPayloadBytes = 0xFFFFFFFFu; }).find("maxPayloadBytes"),
        std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) { o.maxConnections = 0; }).find("maxConnections"),
              std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) {
                  o.reliableQueueLimit = SIZE_MAX;
              }).find("reliableQueueLimit"),
              std::string::npos);
    EXPECT_NE(
        refused([](ServerOptions& o) { o.receiverByteLimit = 1u << 20; }).find("receiverByteLimit"),
        std::string::npos);
    EXPECT_NE(refused([](ServerOptions& o) {
                  o.memoryBudget = o.receiverByteLimit - 1;
              }).find("memoryBudget"),
              std::string::npos);
    EXPECT_THROW(RoutingCore(
                     [] {
                         ServerOptions o = coreOptions();
                         o.peerTimeout = 0ns;
                         return o;
                     }(),
                     TimePoint{}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace rosa::hub
