// rosad's camera module in-process, end to end: a ground module on the hub starts the
// simulated camera, frames come back latest-only with their sequence and capture time; a
// camera unplugged mid-stream is reported in the module's status, retried, and found
// again, while the rest of rosad (the marker module) keeps answering.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <functional>
#include <thread>

#include "rosa/camera_protocol/protocol.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/marker/messages.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_camera/camera_module.h"
#include "rosa/rosad_marker/marker_module.h"

namespace rosa::rosad_camera {

// The tests read and write the camera's hub payloads throughout.
using namespace camera_protocol;
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

const std::string kSecret = "camera-test-secret-0123456789";

bool waitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!condition()) {
        if (std::chrono::steady_clock::now() > deadline)
            return false;
        std::this_thread::sleep_for(2ms);
    }
    return true;
}

class CameraModuleTest : public ::testing::Test {
  protected:
    void SetUp() override {
        hub::ServerOptions options;
        options.listen = {"127.0.0.1", 0};
        options.secret = kSecret;
        server_ = std::make_unique<hub::Server>(options);
        server_->start();
    }

    void startDaemon(json cameraSection) {
        rosad::DaemonConfig config;
        config.hub = {"127.0.0.1", server_->port()};
        config.simulate = true;
        config.modules = {{"camera", cameraSection},
                          {"marker", {{"status_period_ms", 200}, {"publish_period_ms", 200}}}};
        daemon_ = std::make_unique<rosad::Daemon>(config, kSecret);
        daemon_->addModule(rosad_marker::makeMarkerModule());
        rosad::SimulatedRover& world = daemon_->simulatedRover();
        auto faults = faults_;
        CameraModuleOptions options;
        options.source = [&world, faults] {
            return withFaults(makeSimulatedSource(world), faults);
        };
        daemon_->addModule(makeCameraModule(options));
        loop_ = std::thread([this] { daemon_->run(); });
        ASSERT_TRUE(waitFor([&] { return daemon_->running(); }));
        hub::ClientOptions ground;
        ground.hub = {"127.0.0.1", server_->port()};
        ground.secret = kSecret;
        ground.moduleName = "viewer";
        ground_ = std::make_unique<hub::Client>(ground);
        ground_->connect();
        ASSERT_TRUE(ground_->subscribe({msg::CameraImage, std::nullopt, "rosad"}));
        ASSERT_TRUE(ground_->subscribe({msg::MarkerState, std::nullopt, "rosad"}));
    }

    void TearDown() override {
        if (ground_)
            ground_->close();
        if (daemon_) {
            daemon_->requestStop();
            loop_.join();
        }
    }

    void command(std::uint16_t minor, const json& body = json::object()) {
        ASSERT_EQ(
            ground_->send("rosad", msg::CameraCommand, minor, hub::Message::bytes(body.dump())),
            hub::SendStatus::Queued);
    }

    std::optional<CameraFrame> nextFrame(Duration timeout = 5s) {
        auto m = ground_->receive({msg::CameraImage, Frame, "rosad"}, timeout);
        if (!m)
            return std::nullopt;
        return decodeFrame(m->payload);
    }

    // The first status that satisfies `wanted`, within the time-out.
    std::optional<CameraStatus> statusWhere(const std::function<bool(const CameraStatus&)>& wanted,
                                            Duration timeout = 5s) {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < deadline) {
            auto m = ground_->receive({msg::CameraImage, Status, "rosad"}, 100ms);
            if (!m)
                continue;
            const CameraStatus s = statusFromJson(json::parse(m->payloadText()));
            if (wanted(s))
                return s;
        }
        return std::nullopt;
    }

    std::shared_ptr<CameraFaults> faults_ = std::make_shared<CameraFaults>();
    std::unique_ptr<hub::Server> server_;
    std::unique_ptr<rosad::Daemon> daemon_;
    std::thread loop_;
    std::unique_ptr<hub::Client> ground_;
};

// Issue 22: a Start with bytes that are not UTF-8 stopped the Status (its reason quoted
// them, and the dump threw) until the next valid Start. The Status goes on.
TEST_F(CameraModuleTest, AStartWithBytesThatAreNotUtf8DoesNotStopTheStatus) {
    startDaemon({{"status_period_ms", 100}});
    ASSERT_TRUE(statusWhere([](const CameraStatus& s) { return s.state == "off"; }));
    ASSERT_EQ(ground_->send("rosad", msg::CameraCommand, Start,
                            hub::Message::bytes("{\"rate_hz\": \"\xff\xfe\"}")),
              hub::SendStatus::Queued);
    const auto refused = statusWhere([](const CameraStatus& s) {
        return s.reason.find("last Start refused") != std::string::npos;
    });
    ASSERT_TRUE(refused);
    // Statuses keep coming at the period (not only one), still saying why.
    int more = 0;
    const auto until = std::chrono::steady_clock::now() + 1s;
    while (std::chrono::steady_clock::now() < until)
        if (ground_->receive({msg::CameraImage, Status, "rosad"}, 100ms))
            ++more;
    EXPECT_GE(more, 4);
}

TEST_F(CameraModuleTest, StartStreamsJpegFramesWithSequenceAndCaptureTimeAndStopTurnsItOff) {
    startDaemon({{"status_period_ms", 200}});
    ASSERT_TRUE(statusWhere([](const CameraStatus& s) { return s.state == "off"; }));
    EXPECT_FALSE(nextFrame(300ms)) << "frames before Start";
    command(Start, {{"rate_hz", 20}, {"width", 320}, {"height", 240}, {"quality", 70}});
    std::vector<CameraFrame> frames;
    while (frames.size() < 5) {
        auto f = nextFrame();
        ASSERT_TRUE(f) << "no frame after " << frames.size();
        frames.push_back(*f);
    }
    const auto nowUs = std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
    for (std::size_t i = 1; i < frames.size(); ++i) {
        EXPECT_GT(frames[i].header.sequence, frames[i - 1].header.sequence);
        EXPECT_GE(frames[i].header.captureTimeUs, frames[i - 1].header.captureTimeUs);
    }
    EXPECT_LT(nowUs - frames.back().header.captureTimeUs, 2'000'000);
    EXPECT_GT(nowUs - frames.back().header.captureTimeUs, 0);
    EXPECT_EQ(frames.back().header.width, 320);
    EXPECT_EQ(frames.back().header.quality, 70);
    EXPECT_FALSE(frames.back().header.pose.valid);  // no mobility module here
    const cv::Mat image = cv::imdecode(frames.back().jpeg, cv::IMREAD_COLOR);
    ASSERT_EQ(image.size(), cv::Size(320, 240));
    EXPECT_GT(cv::mean(image)[2], 40);  // a picture, not a black frame
    const auto streaming = statusWhere(
        [](const CameraStatus& s) { return s.state == "streaming" && s.framesSent > 0; });
    ASSERT_TRUE(streaming);
    EXPECT_EQ(streaming->source, "simulated rover camera");
    EXPECT_EQ(streaming->deliveredWidth, 320);

    command(Stop);
    ASSERT_TRUE(statusWhere([](const CameraStatus& s) { return s.state == "off"; }));
    while (ground_->tryReceive({msg::CameraImage, Frame, "rosad"})) {
    }
    EXPECT_FALSE(nextFrame(400ms)) << "frames after Stop";
}

TEST_F(CameraModuleTest, ACameraUnpluggedMidStreamIsReportedRetriedAndFoundAgain) {
    startDaemon({{"retry_ms", 100}, {"status_period_ms", 200}});
    command(Start, {{"rate_hz", 25}, {"width", 160}, {"height", 120}});
    const auto before = nextFrame();
    ASSERT_TRUE(before);

    faults_->unplugged = true;
    const auto failed = statusWhere([](const CameraStatus& s) { return s.state == "failed"; });
    ASSERT_TRUE(failed);
    EXPECT_NE(failed->reason.find("unplugged"), std::string::npos) << failed->reason;
    EXPECT_GE(failed->failures, 1u);
    // It keeps retrying while unplugged (each attempt counts) ...
    ASSERT_TRUE(
        statusWhere([&](const CameraStatus& s) { return s.failures >= failed->failures + 2; }));
    // ... and the rest of rosad keeps working: the marker board still answers.
    while (ground_->tryReceive({msg::MarkerState, std::nullopt, "rosad"})) {
    }
    ASSERT_EQ(ground_->send("rosad", msg::MarkerCommand, marker::kQueryBoard,
                            hub::Message::bytes("{\"id\": 5}")),
              hub::SendStatus::Queued);
    EXPECT_TRUE(ground_->receive({msg::MarkerState, marker::kCommandResult, "rosad"}, 3s));

    faults_->unplugged = false;
    ASSERT_TRUE(statusWhere([](const CameraStatus& s) { return s.state == "streaming"; }));
    while (ground_->tryReceive({msg::CameraImage, Frame, "rosad"})) {
    }
    const auto after = nextFrame();
    ASSERT_TRUE(after);
    EXPECT_GT(after->header.sequence, before->header.sequence);
}

TEST_F(CameraModuleTest, ABadStartIsRefusedAndSaidInTheStatus) {
    startDaemon({{"status_period_ms", 200}});
    command(Start, {{"rate_hz", 500}});
    const auto refused = statusWhere(
        [](const CameraStatus& s) { return s.reason.find("rate_hz") != std::string::npos; });
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->state, "off");
    EXPECT_FALSE(nextFrame(300ms));
}

TEST(V4l2Source, WithoutACameraTheErrorNamesTheDevice) {
    auto source = makeV4l2Source(63);
    EXPECT_EQ(source->description(), "V4L2 device 63 (/dev/video63)");
    try {
        source->open(640, 480);
        ADD_FAILURE() << "opened /dev/video63";
    } catch (const CameraError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/video63"), std::string::npos) << e.what();
    }
    EXPECT_THROW(source->grab(), CameraError);
}

TEST(CameraModuleConfig, AMissingRealCameraIsReportedAndRosadRunsOn) {
    hub::ServerOptions options;
    options.listen = {"127.0.0.1", 0};
    options.secret = kSecret;
    hub::Server server(options);
    server.start();
    rosad::DaemonConfig config;
    config.hub = {"127.0.0.1", server.port()};
    config.modules = {{"camera", {{"device", 63}, {"retry_ms", 100}, {"status_period_ms", 100}}}};
    rosad::Daemon daemon(config, kSecret);
    daemon.addModule(makeCameraModule());
    std::thread loop([&] { daemon.run(); });
    ASSERT_TRUE(waitFor([&] { return daemon.running(); }));
    hub::ClientOptions ground;
    ground.hub = config.hub;
    ground.secret = kSecret;
    ground.moduleName = "viewer";
    hub::Client client(ground);
    client.connect();
    client.subscribe({msg::CameraImage, std::nullopt, "rosad"});
    client.send("rosad", msg::CameraCommand, Start, hub::Message::bytes("{}"));
    std::optional<CameraStatus> failed;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (!failed && std::chrono::steady_clock::now() < deadline) {
        if (auto m = client.receive({msg::CameraImage, Status, "rosad"}, 100ms)) {
            const auto s = statusFromJson(json::parse(m->payloadText()));
            if (s.state == "failed")
                failed = s;
        }
    }
    ASSERT_TRUE(failed);
    EXPECT_NE(failed->reason.find("/dev/video63"), std::string::npos) << failed->reason;
    EXPECT_EQ(failed->source, "V4L2 device 63 (/dev/video63)");
    EXPECT_TRUE(daemon.running());
    client.close();
    daemon.requestStop();
    loop.join();
}

TEST(CameraModuleConfig, UnknownKeysAndBadValuesStopRosadFromStarting) {
    hub::ServerOptions options;
    options.listen = {"127.0.0.1", 0};
    options.secret = kSecret;
    hub::Server server(options);
    server.start();
    for (const json& section : {json{{"fps", 5}}, json{{"rate_hz", 0}}, json{{"device", -1}}}) {
        rosad::DaemonConfig config;
        config.hub = {"127.0.0.1", server.port()};
        config.simulate = true;
        config.modules = {{"camera", section}};
        rosad::Daemon daemon(config, kSecret);
        daemon.addModule(makeCameraModule());
        EXPECT_THROW(daemon.run(), std::invalid_argument) << section.dump();
    }
}

}  // namespace
}  // namespace rosa::rosad_camera
