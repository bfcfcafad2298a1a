// rosad's marker module end to end in-process: a ground module on the hub -> rosad ->
// a real pty -> the board simulator, and the board's own state read back.
#include <gtest/gtest.h>

#include <thread>

#include "rosa/core/message_types.h"
#include "rosa/marker/messages.h"
#include "rosa/marker/simulator.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_marker/marker_module.h"
#include "support.h"

namespace rosa::rosad {
namespace {

using namespace std::chrono_literals;
using marker::LedState;
using rosa::Led;
using testing::waitFor;

class MarkerModuleTest : public ::testing::Test {
  protected:
    void startDaemon(DaemonConfig config) {
        daemon_ = std::make_unique<Daemon>(config, testing::kSecret);
        daemon_->addModule(rosad_marker::makeMarkerModule());
        loop_ = std::thread([this] { daemon_->run(); });
        ASSERT_TRUE(waitFor([&] { return daemon_->running(); }));
        ground_ = testing::connectGround(server_->port(), "marker-control");
    }
    DaemonConfig configFor(const std::string& port) {
        DaemonConfig config;
        config.hub = {"127.0.0.1", server_->port()};
        config.modules = {
            {"marker", {{"port", port}, {"status_period_ms", 200}, {"publish_period_ms", 200}}}};
        return config;
    }
    void TearDown() override {
        if (daemon_) {
            daemon_->requestStop();
            loop_.join();
        }
    }
    // Sends a request and waits for its result.
    marker::BoardEvent request(std::uint16_t minor, const std::string& payload) {
        const hub::SendStatus sent =
            ground_->send("rosad", msg::MarkerCommand, minor, hub::Message::bytes(payload));
        EXPECT_EQ(sent, hub::SendStatus::Queued);
        hub::Filter filter;
        filter.major = msg::MarkerState;
        filter.minor = marker::kCommandResult;
        const auto reply = ground_->receive(filter, 3s);
        if (!reply) {
            ADD_FAILURE() << "no result for " << payload;
            return {};
        }
        return marker::parseBoardEvent(reply->minor, reply->payloadText());
    }

    std::unique_ptr<hub::Server> server_ = testing::startHub();
    std::unique_ptr<Daemon> daemon_;
    std::thread loop_;
    std::unique_ptr<hub::Client> ground_;
};

TEST_F(MarkerModuleTest, CommandsReachTheBoardAndItsStateComesBack) {
    marker::PtyBoardSimulator board;
    startDaemon(configFor(board.devicePath()));
    ASSERT_TRUE(ground_->subscribe({msg::MarkerState, marker::kBoardState, ""}));

    const marker::BoardEvent set =
        request(marker::kSetLed, R"({"id": 41, "led": "front", "brightness": 180, "on": true})");
    EXPECT_TRUE(set.ok) << set.error;
    EXPECT_EQ(set.id, 41u);
    EXPECT_EQ(set.leds[Led::Front], (LedState{true, 180}));
    // The board itself, not rosad's idea of it:
    EXPECT_EQ(board.state()[Led::Front], (LedState{true, 180}));

    const marker::BoardEvent dim =
        request(marker::kSetLed, R"({"id": 42, "led": "rear", "brightness": 30})");
    EXPECT_TRUE(dim.ok);
    EXPECT_EQ(board.state()[Led::Rear], (LedState{false, 30}));  // remembered, still off

    const marker::BoardEvent query = request(marker::kQueryBoard, R"({"id": 43})");
    EXPECT_TRUE(query.ok);
    EXPECT_EQ(query.leds, board.state());

    // The published state catches up with the board.
    hub::Filter published;
    published.major = msg::MarkerState;
    published.minor = marker::kBoardState;
    ASSERT_TRUE(waitFor([&] {
        const auto message = ground_->receive(published, 100ms);
        return message && marker::parseBoardEvent(message->minor, message->payloadText()).leds ==
                              board.state();
    }));
}

TEST_F(MarkerModuleTest, ABadCommandIsAnsweredWithTheReasonAndChangesNothing) {
    marker::PtyBoardSimulator board;
    startDaemon(configFor(board.devicePath()));
    const marker::BoardEvent bad =
        request(marker::kSetLed, R"({"id": 5, "led": "left", "on": true})");
    EXPECT_FALSE(bad.ok);
    EXPECT_NE(bad.error.find("left"), std::string::npos) << bad.error;
    const marker::BoardEvent level =
        request(marker::kSetLed, R"({"id": 6, "led": "rear", "brightness": 999})");
    EXPECT_FALSE(level.ok);
    EXPECT_NE(level.error.find("brightness"), std::string::npos) << level.error;
    const marker::BoardEvent garbage = request(marker::kSetLed, "\x01\x02not json");
    EXPECT_FALSE(garbage.ok);
    EXPECT_EQ(board.state(), marker::BoardState{});
}

// Issue 22: the refusal quotes the command's bytes; invalid UTF-8 among them must not
// lose the answer (nlohmann's dump throws type_error 316 on it).
TEST_F(MarkerModuleTest, ACommandWithBytesThatAreNotUtf8IsStillAnswered) {
    marker::PtyBoardSimulator board;
    startDaemon(configFor(board.devicePath()));
    for (const std::string& payload :
         {std::string("{\"id\": 5, \"led\": \"\xff\xfe\", \"on\": true}"),
          std::string("\xc0\x80\xff"), std::string("{\"\xff\": 1}")}) {
        const marker::BoardEvent bad = request(marker::kSetLed, payload);
        EXPECT_FALSE(bad.ok);
        EXPECT_FALSE(bad.error.empty());
    }
    EXPECT_TRUE(request(marker::kQueryBoard, "{}").ok);  // and the module goes on
    EXPECT_EQ(board.state(), marker::BoardState{});
}

TEST_F(MarkerModuleTest, AnUnpluggedBoardIsReportedAndFoundAgain) {
    auto board = std::make_unique<marker::PtyBoardSimulator>(
        std::filesystem::temp_directory_path() /
        ("rosa-marker-test-" + std::to_string(::getpid())));
    const std::string port = board->devicePath();
    startDaemon(configFor(port));
    ASSERT_TRUE(request(marker::kSetLed, R"({"led": "middle", "on": true})").ok);

    board.reset();  // unplugged
    ASSERT_TRUE(ground_->subscribe({msg::MarkerState, marker::kBoardState, ""}));
    hub::Filter published;
    published.major = msg::MarkerState;
    published.minor = marker::kBoardState;
    ASSERT_TRUE(waitFor([&] {
        const auto message = ground_->receive(published, 100ms);
        return message && !marker::parseBoardEvent(message->minor, message->payloadText()).boardOk;
    }));
    const marker::BoardEvent refused = request(marker::kSetLed, R"({"led": "rear", "on": true})");
    EXPECT_FALSE(refused.ok);
    EXPECT_NE(refused.error.find("not reachable"), std::string::npos) << refused.error;

    board = std::make_unique<marker::PtyBoardSimulator>(port);  // plugged in again
    ASSERT_TRUE(waitFor([&] {
        const auto message = ground_->receive(published, 100ms);
        return message && marker::parseBoardEvent(message->minor, message->payloadText()).boardOk;
    }));
    EXPECT_TRUE(request(marker::kSetLed, R"({"led": "rear", "on": true})").ok);
    EXPECT_TRUE(board->state()[Led::Rear].on);
}

TEST_F(MarkerModuleTest, SimRunsItsOwnBoardOnAPty) {
    DaemonConfig config = configFor("/dev/does-not-matter");
    config.simulate = true;
    startDaemon(config);
    ASSERT_TRUE(waitFor([&] { return request(marker::kQueryBoard, "{}").ok; }));
    const marker::BoardEvent on = request(marker::kSetLed, R"({"led": "rear", "on": true})");
    EXPECT_TRUE(on.ok);
    EXPECT_TRUE(on.leds[Led::Rear].on);
    EXPECT_NE(on.port, "/dev/does-not-matter");
}

}  // namespace
}  // namespace rosa::rosad
