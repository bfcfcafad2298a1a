// The hub and its client library over real sockets on 127.0.0.1:0.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "hub_test_util.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/protocol.h"
#include "rosa/hub/raw_peer.h"
#include "rosa/testing/paths.h"

namespace rosa::hub {

using namespace std::chrono_literals;
namespace {

using namespace testing;
using wire::FrameType;

class HubServer : public ::testing::Test {
  protected:
    void SetUp() override {
        server_ = std::make_unique<Server>(fastServerOptions());
        server_->start();
        port_ = server_->port();
        endpoint_ = Endpoint{"127.0.0.1", port_};
    }
    std::unique_ptr<Server> server_;
    std::uint16_t port_ = 0;
    Endpoint endpoint_;
};

TEST_F(HubServer, ModulesRegisterAndSendToANameOrAnId) {
    auto ground = connectClient(port_, "ground");
    auto rover = connectClient(port_, "rosad");
    EXPECT_NE(ground->id(), kNoModule);
    EXPECT_NE(ground->id(), rover->id());
    EXPECT_FALSE(ground->reconnectToken().empty());

    EXPECT_EQ(ground->send("rosad", msg::MarkerCommand, 1, Message::bytes("on rear")),
              SendStatus::Queued);
    auto m = rover->receive({}, 2s);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->major, msg::MarkerCommand);
    EXPECT_EQ(m->minor, 1);
    EXPECT_EQ(m->senderName, "ground");
    EXPECT_EQ(m->senderId, ground->id());
    EXPECT_EQ(m->targetName, "rosad");
    EXPECT_EQ(m->payloadText(), "on rear");

    EXPECT_EQ(rover->send(ground->id(), msg::MarkerState, 0, Message::bytes("{}")),
              SendStatus::Queued);
    auto reply = ground->receive({}, 2s);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->senderName, "rosad");

    EXPECT_EQ(ground->send("nobody", 100, 0, {}), SendStatus::NoSuchTarget);
    EXPECT_EQ(ground->send(ModuleId{999}, 100, 0, {}), SendStatus::NoSuchTarget);
    EXPECT_EQ(server_->stats()["totals"]["no_such_target"], 2);
}

TEST_F(HubServer, SubscribersGetPublishedMessagesByTypeAndSender) {
    auto a = connectClient(port_, "a");
    auto b = connectClient(port_, "b");
    auto listener = connectClient(port_, "listener");
    ASSERT_TRUE(listener->subscribe({msg::MarkerState, std::nullopt, ""}));
    ASSERT_TRUE(listener->subscribe({msg::MobilityStatus, 2, "b"}));

    ASSERT_TRUE(a->publish(msg::MarkerState, 0, Message::bytes("one"), Delivery::Reliable));
    ASSERT_TRUE(a->publish(msg::MobilityStatus, 2, Message::bytes("not from b")));
    ASSERT_TRUE(b->publish(msg::MobilityStatus, 1, Message::bytes("wrong minor")));
    ASSERT_TRUE(b->publish(msg::MobilityStatus, 2, Message::bytes("from b")));

    auto first = listener->receive({}, 2s);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->payloadText(), "one");
    EXPECT_EQ(first->routing, Routing::Publish);
    auto second = listener->receive({}, 2s);
    ASSERT_TRUE(second);
    EXPECT_EQ(second->payloadText(), "from b");
    EXPECT_FALSE(listener->receive({}, 100ms));
    EXPECT_FALSE(a->receive({}, 0s)) << "a publisher does not hear itself";
}

TEST_F(HubServer, ReceiveFiltersLeaveOtherMessagesQueued) {
    auto sender = connectClient(port_, "sender");
    auto receiver = connectClient(port_, "receiver");
    ASSERT_EQ(sender->send("receiver", 100, 1, Message::bytes("first")), SendStatus::Queued);
    ASSERT_EQ(sender->send("receiver", 200, 5, Message::bytes("second")), SendStatus::Queued);
    ASSERT_TRUE(eventually([&] { return receiver->pending() == 2; }));
    Filter mobility;
    mobility.major = 200;
    auto m = receiver->receive(mobility, 1s);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->payloadText(), "second");
    Filter otherSender;
    otherSender.sender = "someone-else";
    EXPECT_FALSE(receiver->receive(otherSender, 50ms));
    EXPECT_EQ(receiver->pending(), 1u);
    EXPECT_EQ(receiver->receive({}, 0s)->payloadText(), "first");
}

TEST_F(HubServer, BroadcastReachesEveryoneButTheSender) {
    auto a = connectClient(port_, "a");
    auto b = connectClient(port_, "b");
    auto c = connectClient(port_, "c");
    ASSERT_TRUE(a->broadcast(1, 9, Message::bytes("all")));
    EXPECT_EQ(b->receive({}, 2s)->routing, Routing::Broadcast);
    EXPECT_TRUE(c->receive({}, 2s));
    EXPECT_FALSE(a->receive({}, 50ms));
}

TEST_F(HubServer, ServicesAreDeclaredAndDiscovered) {
    auto rover = connectClient(port_, "rosad");
    auto ground = connectClient(port_, "ground");
    ASSERT_TRUE(rover->declareServices(
        {Service{msg::MarkerCommand, 0, Service::Role::Accepts, "marker board commands"},
         Service{msg::MarkerState, 0, Service::Role::Provides, "marker board state"}}));
    const auto providers = ground->discover(msg::MarkerState);
    ASSERT_EQ(providers.size(), 1u);
    EXPECT_EQ(providers[0].name, "rosad");
    EXPECT_EQ(providers[0].id, rover->id());
    EXPECT_EQ(providers[0].services.size(), 2u);
    EXPECT_TRUE(ground->discover(msg::MobilityStatus).empty());
    EXPECT_EQ(ground->listModules().size(), 2u);
}

TEST_F(HubServer, PingMeasuresTheRoundTripToAModuleOrTheHub) {
    auto a = connectClient(port_, "a");
    auto b = connectClient(port_, "b");
    auto toB = a->ping("b");
    ASSERT_TRUE(toB);
    EXPECT_GT(toB->count(), 0);
    EXPECT_LT(*toB, 1s);
    EXPECT_TRUE(a->ping(""));
    EXPECT_FALSE(a->ping("nobody", 500ms));
}

TEST_F(HubServer, ANameHeldByALiveModuleCannotBeTaken) {
    auto owner = connectClient(port_, "rosad");
    Client thief(clientOptions(port_, "rosad"));
    try {
        thief.connect();
        FAIL() << "the second 'rosad' was registered";
    } catch (const HubError& e) {
        EXPECT_EQ(e.kind(), HubError::Kind::NameTaken);
        EXPECT_NE(std::string(e.what()).find("held by a live module"), std::string::npos);
    }
    auto other = connectClient(port_, "other");
    EXPECT_EQ(other->send("rosad", 100, 0, {}), SendStatus::Queued);
    EXPECT_EQ(owner->receive({}, 2s)->senderName, "other");
    EXPECT_EQ(server_->stats()["refusals"]["name_taken"], 1);
    // Once the owner is gone, the name is free again.
    owner->close();
    ASSERT_TRUE(eventually([&] { return other->listModules().size() == 1; }));
    auto successor = connectClient(port_, "rosad");
    EXPECT_TRUE(successor->connected());
}

TEST_F(HubServer, AWrongSecretIsRefused) {
    Client intruder(clientOptions(port_, "intruder", "not-the-secret-at-all"));
    try {
        intruder.connect();
        FAIL() << "joined without the secret";
    } catch (const HubError& e) {
        EXPECT_EQ(e.kind(), HubError::Kind::AuthRefused);
    }
    EXPECT_EQ(server_->stats()["refusals"]["wrong_secret"], 1);
    EXPECT_EQ(server_->stats()["modules"], 0);
}

TEST_F(HubServer, AReplayedHandshakeIsRefused) {
    std::vector<std::vector<std::uint8_t>> captured;
    {
        RawPeer genuine(endpoint_);
        ASSERT_TRUE(genuine.authenticate(kSecret, &captured));
        ASSERT_NE(genuine.registerAs("genuine"), kNoModule);
    }
    ASSERT_EQ(captured.size(), 2u);  // Hello, Auth
    RawPeer replayer(endpoint_);
    replayer.sendBytes(captured[0]);
    auto challenge = replayer.readFrame(2s);
    ASSERT_TRUE(challenge);
    ASSERT_EQ(challenge->type, FrameType::Challenge);
    replayer.sendBytes(captured[1]);
    auto result = replayer.readFrame(2s);
    ASSERT_TRUE(result);
    ASSERT_EQ(result->type, FrameType::AuthResult);
    EXPECT_FALSE(wire::decodeAuthResult(result->body).accepted);
    EXPECT_TRUE(replayer.waitClosed(2s));
    EXPECT_EQ(server_->stats()["refusals"]["wrong_secret"], 1);
}

TEST_F(HubServer, GarbageOnThePortClosesThatConnectionOnly) {
    auto a = connectClient(port_, "a");
    auto b = connectClient(port_, "b");
    const std::string http = "GET / HTTP/1.1\r\nHost: rover\r\n\r\n";
    RawPeer web(endpoint_);
    web.sendBytes(std::vector<std::uint8_t>(http.begin(), http.end()));
    EXPECT_TRUE(web.waitClosed(2s));
    // A valid header announcing a 4 GiB frame is refused before the body arrives.
    RawPeer huge(endpoint_);
    huge.sendBytes({0x52, 0x48, 1, 1, 0xFF, 0xFF, 0xFF, 0xFF});
    EXPECT_TRUE(huge.waitClosed(2s));
    // So is an oversized message after registration.
    RawPeer big(endpoint_);
    ASSERT_TRUE(big.authenticate(kSecret));
    ASSERT_NE(big.registerAs("big"), kNoModule);
    big.sendBytes({0x52, 0x48, 1, 20, 0x7F, 0xFF, 0xFF, 0xFF});
    EXPECT_TRUE(big.waitClosed(2s));
    // A malformed body from a registered module, too.
    RawPeer bad(endpoint_);
    ASSERT_TRUE(bad.authenticate(kSecret));
    ASSERT_NE(bad.registerAs("bad"), kNoModule);
    bad.sendFrame(FrameType::Message, {1, 2, 3});
    EXPECT_TRUE(bad.waitClosed(2s));
    EXPECT_GE(server_->stats()["refusals"]["protocol_error"], 4);
    EXPECT_EQ(a->send("b", 100, 0, Message::bytes("still here")), SendStatus::Queued);
    EXPECT_EQ(b->receive({}, 2s)->payloadText(), "still here");
}

TEST_F(HubServer, APeerThatNeverCompletesTheHandshakeIsDropped) {
    RawPeer silent(endpoint_);
    EXPECT_TRUE(silent.waitClosed(3s));
    EXPECT_EQ(server_->stats()["refusals"]["handshake_deadline"], 1);
    RawPeer authenticatedOnly(endpoint_);
    ASSERT_TRUE(authenticatedOnly.authenticate(kSecret));
    EXPECT_TRUE(authenticatedOnly.waitClosed(3s));
}

TEST_F(HubServer, AClientKilledMidFrameIsRemovedAndOthersCarryOn) {
    auto a = connectClient(port_, "a");
    auto b = connectClient(port_, "b");
    {
        RawPeer victim(endpoint_);
        ASSERT_TRUE(victim.authenticate(kSecret));
        ASSERT_NE(victim.registerAs("victim"), kNoModule);
        ASSERT_EQ(a->listModules().size(), 3u);
        auto frame = wire::encodeFrame(
            FrameType::Message,
            wire::encode(wire::MessageBody{
                0, Message{100, 0, "", 0, "b", 0, Routing::Unicast, Delivery::Reliable,
                           std::vector<std::uint8_t>(1000, 1)}}));
        frame.resize(frame.size() / 2);
        victim.sendBytes(frame);
    }  // the socket closes with half a frame sent
    ASSERT_TRUE(eventually([&] { return a->listModules().size() == 2; }));
    EXPECT_FALSE(b->receive({}, 50ms)) << "half a frame was delivered";
    // A peer that stops mid-frame and stays silent is dropped after the peer timeout.
    RawPeer frozen(endpoint_);
    ASSERT_TRUE(frozen.authenticate(kSecret));
    ASSERT_NE(frozen.registerAs("frozen"), kNoModule);
    frozen.sendBytes({0x52, 0x48, 1, 20, 0, 0, 0, 100, 1, 2});
    EXPECT_TRUE(frozen.waitClosed(5s));
    EXPECT_EQ(server_->stats()["refusals"]["silent_dropped"], 1);
    EXPECT_EQ(a->send("b", 100, 0, Message::bytes("ok")), SendStatus::Queued);
    EXPECT_TRUE(b->receive({}, 2s));
}

TEST(HubKill, AProcessKilledMidFrameIsRemoved) {
    // The child is forked before this process starts any thread.
    int portPipe[2], readyPipe[2];
    ASSERT_EQ(pipe(portPipe), 0);
    ASSERT_EQ(pipe(readyPipe), 0);
    const pid_t child = fork();
    if (child == 0) {
        std::uint16_t port = 0;
        if (::read(portPipe[0], &port, sizeof port) != sizeof port)
            _exit(2);
        RawPeer peer({"127.0.0.1", port});
        if (!peer.authenticate(kSecret) || peer.registerAs("doomed") == kNoModule)
            _exit(3);
        auto frame = wire::encodeFrame(
            FrameType::Message,
            wire::encode(wire::MessageBody{
                0, Message{100, 0, "", 0, "survivor", 0, Routing::Unicast, Delivery::Reliable,
                           std::vector<std::uint8_t>(5000, 7)}}));
        frame.resize(frame.size() / 2);
        peer.sendBytes(frame);
        const char ready = 1;
        (void)!::write(readyPipe[1], &ready, 1);
        while (true)
            pause();  // until SIGKILL
    }
    Server server(fastServerOptions());
    server.start();
    auto survivor = connectClient(server.port(), "survivor");
    const std::uint16_t port = server.port();
    ASSERT_EQ(::write(portPipe[1], &port, sizeof port), static_cast<ssize_t>(sizeof port));
    char ready = 0;
    ASSERT_EQ(::read(readyPipe[0], &ready, 1), 1);
    ASSERT_EQ(survivor->listModules().size(), 2u);
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status));
    ASSERT_TRUE(eventually([&] { return survivor->listModules().size() == 1; }));
    EXPECT_FALSE(survivor->receive({}, 50ms)) << "half a frame was delivered";
    auto other = connectClient(server.port(), "other");
    EXPECT_EQ(other->send("survivor", 100, 0, Message::bytes("ok")), SendStatus::Queued);
    EXPECT_TRUE(survivor->receive({}, 2s));
    for (int fd : {portPipe[0], portPipe[1], readyPipe[0], readyPipe[1]})
        ::close(fd);
}

TEST_F(HubServer, ManyClientsAllReceiveAPublish) {
    constexpr int kClients = 40;
    std::vector<std::unique_ptr<Client>> clients;
    for (int i = 0; i < kClients; ++i) {
        clients.push_back(connectClient(port_, "client-" + std::to_string(i)));
        ASSERT_TRUE(clients.back()->subscribe({msg::Localization, std::nullopt, ""}));
    }
    auto source = connectClient(port_, "tracker");
    ASSERT_TRUE(source->publish(msg::Localization, 0, Message::bytes("x=1.5"), Delivery::Reliable));
    for (auto& c : clients) {
        auto m = c->receive({}, 3s);
        ASSERT_TRUE(m) << c->name();
        EXPECT_EQ(m->payloadText(), "x=1.5");
    }
    EXPECT_EQ(server_->stats()["modules"], kClients + 1);
}

class HubServerStall : public ::testing::Test {};

TEST_F(HubServerStall, AStalledSubscriberStallsNoOneAndItsDropsAreCounted) {
#if defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "the 60 rounds must end within the 1.5 s write deadline on real time; "
                    "ThreadSanitizer's slowdown runs past it and the stalled module is "
                    "dropped before the test looks at it";
#endif
    ServerOptions options = fastServerOptions();
    options.reliableQueueLimit = 8;
    options.writeTimeout = 1500ms;
    options.peerTimeout = 10s;
    Server server(options);
    server.start();
    const Endpoint endpoint{"127.0.0.1", server.port()};

    RawPeer stalled(endpoint, 4096);
    ASSERT_TRUE(stalled.authenticate(kSecret));
    ASSERT_NE(stalled.registerAs("stalled"), kNoModule);
    ASSERT_TRUE(stalled.subscribe({msg::CameraImage, std::nullopt, ""}));
    // From here on it never reads.

    auto camera = connectClient(server.port(), "camera");
    auto viewer = connectClient(server.port(), "viewer");
    auto ground = connectClient(server.port(), "ground");
    auto rover = connectClient(server.port(), "rosad");
    ASSERT_TRUE(viewer->subscribe({msg::CameraImage, std::nullopt, ""}));

    const std::vector<std::uint8_t> frame(200 * 1024, 0x42);
    int viewed = 0;
    for (int i = 0; i < 60; ++i) {
        ASSERT_TRUE(camera->publish(msg::CameraImage, 0, frame, Delivery::LatestOnly));
        // Commands go through while images pile up at the stalled subscriber.
        ASSERT_EQ(ground->send("rosad", msg::MobilityCommand, 1, Message::bytes("stop")),
                  SendStatus::Queued);
        ASSERT_TRUE(rover->receive({}, 2s)) << "command " << i << " did not arrive";
        while (viewer->tryReceive())
            ++viewed;
    }
    ASSERT_TRUE(eventually([&] {
        while (viewer->tryReceive())
            ++viewed;
        return viewed >= 55;
    })) << "viewed "
        << viewed;
    auto stats = server.stats();
    const auto& modules = stats["per_module"];
    auto it = std::find_if(modules.begin(), modules.end(),
                           [](const nlohmann::json& m) { return m["name"] == "stalled"; });
    ASSERT_NE(it, modules.end());
    EXPECT_GT((*it)["dropped_latest_only"].get<int>(), 0);
    EXPECT_LE((*it)["queued_latest_only"].get<int>(), 1) << "latest-only keeps one per stream";

    // Commands to the stalled module fill its bounded queue and the sender is told.
    SendStatus last = SendStatus::Queued;
    for (int i = 0; i < 20 && last == SendStatus::Queued; ++i) {
        last = ground->send("stalled", msg::MarkerCommand, 0, Message::bytes("on"));
    }
    EXPECT_EQ(last, SendStatus::QueueFull);
    EXPECT_GT(server.stats()["totals"]["rejected_queue_full"].get<int>(), 0);

    // After the write deadline the stalled module is dropped.
    // (Watched through the stats: reading the socket would un-stall it.)
    EXPECT_TRUE(eventually([&] { return server.stats()["refusals"]["stalled_dropped"] == 1; }));
    for (const ModuleInfo& m : ground->listModules())
        EXPECT_NE(m.name, "stalled");
}

TEST(HubRestart, ClientsComeBackWithTheirNamesIdsAndSubscriptions) {
    // Declared before the clients: their callbacks run until they are destroyed.
    std::vector<LinkState> seen;
    std::mutex seenMutex;
    auto first = std::make_unique<Server>(fastServerOptions());
    first->start();
    const std::uint16_t port = first->port();
    auto listener = connectClient(port, "listener");
    auto talker = connectClient(port, "talker");
    ASSERT_TRUE(listener->subscribe({msg::MarkerState, std::nullopt, "talker"}));
    const ModuleId listenerId = listener->id();
    const ModuleId talkerId = talker->id();
    listener->setLinkStateCallback([&](LinkState s) {
        std::lock_guard<std::mutex> lock(seenMutex);
        seen.push_back(s);
    });

    first->stop();
    ASSERT_TRUE(eventually([&] { return !listener->connected() && !talker->connected(); }));
    EXPECT_FALSE(talker->publish(msg::MarkerState, 0, Message::bytes("lost")));
    EXPECT_EQ(talker->send("listener", 100, 0, {}), SendStatus::NotConnected);

    ServerOptions again = fastServerOptions();
    again.listen.port = port;
    Server second(again);
    second.start();
    ASSERT_TRUE(eventually([&] { return listener->connected() && talker->connected(); }, 10s));
    EXPECT_EQ(listener->id(), listenerId);
    EXPECT_EQ(talker->id(), talkerId);
    ASSERT_TRUE(talker->publish(msg::MarkerState, 0, Message::bytes("back"), Delivery::Reliable));
    auto m = listener->receive({}, 2s);
    ASSERT_TRUE(m) << "the subscription was not replayed";
    EXPECT_EQ(m->payloadText(), "back");
    EXPECT_GE(listener->stats().reconnects, 1u);
    std::vector<LinkState> states;
    {
        std::lock_guard<std::mutex> lock(seenMutex);
        states = seen;
    }
    ASSERT_GE(states.size(), 2u);
    EXPECT_EQ(states.front(), LinkState::Reconnecting);
    EXPECT_EQ(states.back(), LinkState::Connected);
}

TEST(HubRestart, ADroppedLinkReclaimsItsIdOnTheSameHub) {
    ServerOptions options = fastServerOptions();
    options.peerTimeout = 600ms;  // the hub drops a silent peer fast
    Server server(options);
    server.start();
    auto client = connectClient(server.port(), "rosad");
    const ModuleId id = client->id();
    const std::string token = client->reconnectToken();
    auto other = connectClient(server.port(), "other");
    ASSERT_NE(other->id(), id);
    client->close();
    ASSERT_TRUE(eventually([&] { return other->listModules().size() == 1; }));
    // Another module registering meanwhile does not get the reserved ID ...
    auto newcomer = connectClient(server.port(), "newcomer");
    EXPECT_NE(newcomer->id(), id);
    // ... nor does one that asks for it with a wrong token ...
    const Endpoint endpoint{"127.0.0.1", server.port()};
    RawPeer forger(endpoint);
    ASSERT_TRUE(forger.authenticate(kSecret));
    std::string wrongToken = token;
    wrongToken[0] = wrongToken[0] == '0' ? '1' : '0';
    const ModuleId forged = forger.registerAs("forger", nullptr, id, wrongToken);
    EXPECT_NE(forged, kNoModule);
    EXPECT_NE(forged, id);
    // ... but the module coming back with its token does.
    RawPeer back(endpoint);
    ASSERT_TRUE(back.authenticate(kSecret));
    EXPECT_EQ(back.registerAs("rosad", nullptr, id, token), id);
}

TEST(HubClient, ConnectsAgainAfterAFailedFirstAttempt) {
    // A port with nothing listening (a hub that was there a moment ago).
    std::uint16_t port = 0;
    {
        Server probe(fastServerOptions());
        probe.start();
        port = probe.port();
    }
    Client client(clientOptions(port, "retrier"));
    try {
        client.connect();
        FAIL() << "connected to a port with no hub";
    } catch (const HubError& e) {
        EXPECT_EQ(e.kind(), HubError::Kind::Unreachable) << e.what();
    }
    EXPECT_EQ(client.linkState(), LinkState::Disconnected);

    ServerOptions options = fastServerOptions();
    options.listen.port = port;
    Server server(options);
    server.start();
    client.connect();  // the same client, once the hub is up
    EXPECT_TRUE(client.connected());
    auto other = connectClient(port, "other");
    EXPECT_EQ(client.send("other", msg::MarkerCommand, 0, Message::bytes("x")), SendStatus::Queued);
    EXPECT_TRUE(other->receive({}, 2s));
    client.close();
    EXPECT_EQ(client.linkState(), LinkState::Disconnected);
    // And once more after a clean close.
    client.connect();
    EXPECT_TRUE(client.connected());
}

TEST(HubClient, ConnectsAgainAfterAFirstAttemptTimedOut) {
    // Something that accepts connections and never answers: the handshake times out.
    const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(listener, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    ASSERT_EQ(::listen(listener, 4), 0);
    ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length), 0);
    const std::uint16_t port = ntohs(address.sin_port);
    ClientOptions options = clientOptions(port, "patient");
    options.connectTimeout = 200ms;
    Client client(options);
    try {
        client.connect();
        FAIL() << "connected to something that never answers";
    } catch (const HubError& e) {
        EXPECT_EQ(e.kind(), HubError::Kind::Timeout) << e.what();
    }
    ::close(listener);

    ServerOptions serverOptions = fastServerOptions();
    serverOptions.listen.port = port;
    Server server(serverOptions);
    server.start();
    client.connect();
    EXPECT_TRUE(client.connected());
    client.close();
}

TEST(HubSecretFile, RefusesMissingShortAndWorldReadableFiles) {
    rosa::testing::TempDir dir;
    const auto path = (dir.path() / "secret").string();
    EXPECT_THROW(readSecretFile(path), std::runtime_error);
    { std::ofstream(path) << "short\n"; }
    chmod(path.c_str(), 0600);
    try {
        readSecretFile(path);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("at least 16"), std::string::npos) << e.what();
    }
    { std::ofstream(path) << "a-long-enough-deployment-secret\n"; }
    chmod(path.c_str(), 0644);
    try {
        readSecretFile(path);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
    }
    chmod(path.c_str(), 0640);
    EXPECT_EQ(readSecretFile(path), "a-long-enough-deployment-secret");
}

}  // namespace
}  // namespace rosa::hub
