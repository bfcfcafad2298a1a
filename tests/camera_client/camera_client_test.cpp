// The rover camera's ground client over a real hub: against a module that plays the
// camera (so frames with chosen sequences, and broken payloads, can be sent), and end to
// end against rosad's camera module on the simulated rover.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>
#include <variant>

#include "fake_camera.h"
#include "rosa/camera_client/camera_client.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_camera/camera_module.h"
#include "rosa/rosad_camera/frame_source.h"

namespace rosa::camera_client {
namespace {

using namespace std::chrono_literals;
namespace cam = camera_protocol;

class CameraClientTest : public ::testing::Test {
  protected:
    void SetUp() override { ground_ = fake_.connect("viewer"); }

    // What the fake camera received, with its minor.
    std::optional<hub::Message> command() {
        return camera().receive({msg::CameraCommand, std::nullopt, "viewer"}, 2s);
    }
    hub::Client& camera() { return fake_.module(); }
    void publishFrame(std::uint64_t sequence) { ASSERT_TRUE(fake_.publishFrame(sequence)); }

    // Waits for the next event that is not monostate.
    CameraEvent next(CameraClient& client) {
        const auto deadline = std::chrono::steady_clock::now() + 3s;
        while (std::chrono::steady_clock::now() < deadline) {
            CameraEvent event = client.receive(100ms);
            if (!std::holds_alternative<std::monostate>(event))
                return event;
        }
        return std::monostate{};
    }

    testing::FakeCamera fake_;
    std::unique_ptr<hub::Client> ground_;
};

TEST_F(CameraClientTest, StartSendsTheRateAndStopTurnsTheCameraOff) {
    CameraClient client(*ground_, "fake-rover");
    ASSERT_TRUE(client.subscribe());
    client.start(7.5);
    auto start = command();
    ASSERT_TRUE(start);
    EXPECT_EQ(start->minor, cam::Start);
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(start->payloadText()).at("rate_hz").get<double>(), 7.5);
    EXPECT_TRUE(client.receiving());
    client.stop();
    auto stop = command();
    ASSERT_TRUE(stop);
    EXPECT_EQ(stop->minor, cam::Stop);
    EXPECT_FALSE(client.receiving());
}

TEST_F(CameraClientTest, ARateOutOfRangeIsRefusedAndNothingIsSent) {
    CameraClient client(*ground_, "fake-rover");
    EXPECT_THROW(client.start(0), std::invalid_argument);
    EXPECT_THROW(client.start(31), std::invalid_argument);
    EXPECT_THROW(client.start(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
    EXPECT_FALSE(client.receiving());
    EXPECT_FALSE(camera().receive({msg::CameraCommand, std::nullopt, ""}, 200ms));
}

TEST_F(CameraClientTest, ARoverThatIsNotOnTheHubIsNamedInTheError) {
    CameraClient client(*ground_, "no-such-rover");
    try {
        client.start(5);
        FAIL() << "start to a missing rover succeeded";
    } catch (const CameraLinkError& e) {
        EXPECT_NE(std::string(e.what()).find("'no-such-rover'"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(client.receiving());
}

TEST_F(CameraClientTest, GapsInTheSequenceCountAsDroppedFrames) {
    CameraClient client(*ground_, "fake-rover");
    ASSERT_TRUE(client.subscribe());
    client.start(5);
    ASSERT_TRUE(command());
    for (std::uint64_t sequence : {10u, 11u, 14u, 15u}) {
        publishFrame(sequence);
        auto event = next(client);
        ASSERT_TRUE(std::holds_alternative<CameraFrame>(event)) << "frame " << sequence;
        EXPECT_EQ(std::get<CameraFrame>(event).header.sequence, sequence);
    }
    EXPECT_EQ(client.stats().framesReceived, 4u);
    EXPECT_EQ(client.stats().dropped, 2u);  // 12 and 13
    ASSERT_TRUE(client.stats().latencyMs);
    EXPECT_LT(*client.stats().latencyMs, 2000);
    // Asking again while receiving (after a reconnect) keeps the figures.
    client.start(5);
    EXPECT_EQ(client.stats().framesReceived, 4u);
}

TEST_F(CameraClientTest, AMalformedFrameIsReportedAndLeavesTheFiguresAlone) {
    CameraClient client(*ground_, "fake-rover");
    ASSERT_TRUE(client.subscribe());
    client.start(5);
    publishFrame(1);
    ASSERT_TRUE(std::holds_alternative<CameraFrame>(next(client)));
    ASSERT_TRUE(fake_.publish(cam::Frame, {'R', 'C', 'F'}));
    auto message = ground_->receive(client.filter(), 2s);
    ASSERT_TRUE(message);
    EXPECT_THROW(client.handle(*message), cam::FrameError);
    ASSERT_TRUE(fake_.publish(cam::Status, hub::Message::bytes("{\"state\":")));
    message = ground_->receive(client.filter(), 2s);
    ASSERT_TRUE(message);
    EXPECT_THROW(client.handle(*message), std::invalid_argument);  // what `rosa vision` skips
    EXPECT_EQ(client.stats().framesReceived, 1u);
    EXPECT_EQ(client.stats().lastSequence, 1u);
}

TEST_F(CameraClientTest, FramesFromAnotherSenderOrBeforeStartAreNotTheStream) {
    CameraClient client(*ground_, "fake-rover");
    ASSERT_TRUE(client.subscribe());
    publishFrame(1);  // not receiving yet
    EXPECT_TRUE(std::holds_alternative<std::monostate>(client.receive(500ms)));
    hub::Message other;
    other.major = msg::CameraImage;
    other.minor = cam::Frame;
    other.senderName = "another-rover";
    client.start(5);
    EXPECT_TRUE(std::holds_alternative<std::monostate>(client.handle(other)));
    EXPECT_EQ(client.stats().framesReceived, 0u);
}

// End to end: rosad's camera module on the simulated rover streams JPEG frames to the
// client, and reports its state.
TEST_F(CameraClientTest, StreamsFromRosadsCameraModule) {
    rosad::DaemonConfig config;
    config.hub = {"127.0.0.1", fake_.port()};
    config.simulate = true;
    config.name = "rosad";
    config.modules = {{"camera", nlohmann::json::object()}};
    rosad::Daemon daemon(config, testing::FakeCamera::kSecret);
    rosad::SimulatedRover& world = daemon.simulatedRover();
    rosad_camera::CameraModuleOptions options;
    options.source = [&world] { return rosad_camera::makeSimulatedSource(world); };
    daemon.addModule(rosad_camera::makeCameraModule(options));
    std::thread loop([&] { daemon.run(); });
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (!daemon.running() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(5ms);
    ASSERT_TRUE(daemon.running());

    CameraClient client(*ground_, "rosad");
    ASSERT_TRUE(client.subscribe());
    client.start(15);
    int frames = 0;
    std::optional<CameraStatus> status;
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (frames < 3 && std::chrono::steady_clock::now() < until) {
        CameraEvent event = client.receive(100ms);
        if (auto* frame = std::get_if<CameraFrame>(&event)) {
            EXPECT_GE(frame->jpeg.size(), 100u);
            EXPECT_EQ(frame->jpeg[0], 0xFF);
            EXPECT_EQ(frame->jpeg[1], 0xD8);
            ++frames;
        } else if (auto* s = std::get_if<CameraStatus>(&event)) {
            status = *s;
        }
    }
    client.queryStatus();
    const auto statusUntil = std::chrono::steady_clock::now() + 3s;
    while (!(status && status->state == "streaming") &&
           std::chrono::steady_clock::now() < statusUntil) {
        CameraEvent event = client.receive(100ms);
        if (auto* s = std::get_if<CameraStatus>(&event))
            status = *s;
    }
    client.stop();
    daemon.requestStop();
    loop.join();
    EXPECT_EQ(frames, 3);
    EXPECT_EQ(client.stats().framesReceived, 3u);
    ASSERT_TRUE(status);
    EXPECT_EQ(status->state, "streaming");
}

}  // namespace
}  // namespace rosa::camera_client
