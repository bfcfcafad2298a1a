// The hub's routing core without sockets or threads: bytes in, bytes out, time from a
// ManualClock. Deadlines and the reclaim window are shown to the nanosecond, with no sleep.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace rosa::hub
