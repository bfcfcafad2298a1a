// ROSA Vision's controller without its window, over a real hub, against a module that plays
// rosad's camera (so each frame's sequence and timing is the test's), on a manual clock for
// the lamp's stale rule.
#include <gtest/gtest.h>

#include <QSettings>
#include <QSignalSpy>
#include <QTest>

#include <filesystem>
#include <fstream>

#include "fake_camera.h"
#include "rosa/rosa_vision_control/controller.h"
#include "rosa/testing/paths.h"

namespace rosa::vision {
namespace {

using namespace std::chrono_literals;
namespace cam = camera_protocol;

class VisionControllerTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto secretPath = dir_.path() / "hub.secret";
        { std::ofstream(secretPath) << testing::FakeCamera::kSecret; }
        std::filesystem::permissions(
            secretPath, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
        settings_ = std::make_unique<QSettings>(
            QString::fromStdString((dir_.path() / "vision.ini").string()), QSettings::IniFormat);
        controller_ = std::make_unique<VisionController>(nullptr, settings_.get(), clock_);
        controller_->setHubPort(fake_.port());
        controller_->setSecretFile(QString::fromStdString(secretPath.string()));
        controller_->setRover("fake-rover");
        controller_->setRateHz(10);
        ASSERT_TRUE(controller_->connectHub()) << controller_->lastError().toStdString();
    }

    // The next command the fake camera got (Qt events run meanwhile).
    std::optional<hub::Message> command() {
        std::optional<hub::Message> m;
        (void)QTest::qWaitFor(
            [&] {
                m = fake_.module().tryReceive({msg::CameraCommand, std::nullopt, ""});
                return m.has_value();
            },
            3000);
        return m;
    }

    void publishFrame(std::uint64_t sequence) { ASSERT_TRUE(fake_.publishFrame(sequence)); }
    // The camera module's Status, as rosad publishes it every second.
    void publishStatus(const std::string& state, std::uint64_t framesSent, std::uint64_t sequence) {
        cam::CameraStatus status;
        status.state = state;
        status.source = "fake camera";
        status.framesSent = framesSent;
        status.sequence = sequence;
        ASSERT_TRUE(
            fake_.publish(cam::Status, hub::Message::bytes(cam::statusToJson(status).dump())));
    }
    bool statusReads(const std::string& state, std::uint64_t framesSent) {
        return QTest::qWaitFor(
            [&] {
                const auto s = controller_->cameraStatus();
                return s && s->state == state && s->framesSent == framesSent;
            },
            3000);
    }
    // Nothing more reaches the fake camera within 300 ms.
    bool noCommand() {
        QTest::qWait(300);
        return !fake_.module().tryReceive({msg::CameraCommand, std::nullopt, ""}).has_value();
    }

    bool framesReach(std::uint64_t n) {
        return QTest::qWaitFor([&] { return controller_->framesReceived() >= n; }, 3000);
    }

    testing::TempDir dir_;
    ManualClock clock_;
    testing::FakeCamera fake_;
    std::unique_ptr<QSettings> settings_;
    std::unique_ptr<VisionController> controller_;
};

TEST_F(VisionControllerTest, ConnectingAsksForTheStatusAndStartAsksForFramesAtTheRate) {
    auto query = command();
    ASSERT_TRUE(query);
    EXPECT_EQ(query->minor, cam::QueryStatus);
    ASSERT_TRUE(controller_->startReceiving());
    auto start = command();
    ASSERT_TRUE(start);
    EXPECT_EQ(start->minor, cam::Start);
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(start->payloadText()).at("rate_hz").get<double>(), 10);
    controller_->stopReceiving();
    auto stop = command();
    ASSERT_TRUE(stop);
    EXPECT_EQ(stop->minor, cam::Stop);
}

TEST_F(VisionControllerTest, TheLampGoesLiveWithFramesAndStaleWithoutThemOnTheClock) {
    ASSERT_TRUE(controller_->startReceiving());
    EXPECT_EQ(controller_->lamp(), Lamp::Waiting);
    publishFrame(1);
    ASSERT_TRUE(framesReach(1));
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
    clock_.advance(100ms);
    publishFrame(2);
    ASSERT_TRUE(framesReach(2));
    EXPECT_NEAR(controller_->framesPerSecond(), 10, 1e-6);  // two frames 100 ms apart
    // 10 Hz: stale after max(1.5 s, 3 frame periods) = 1.5 s without a frame.
    EXPECT_EQ(controller_->staleAfter(), std::chrono::milliseconds(1500));
    clock_.advance(1400ms);
    controller_->checkLink();
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
    clock_.advance(200ms);
    controller_->checkLink();
    EXPECT_EQ(controller_->lamp(), Lamp::Stale);
    EXPECT_EQ(controller_->framesPerSecond(), 0);  // not the rate the stream had
    publishFrame(3);
    ASSERT_TRUE(framesReach(3));
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
}

TEST_F(VisionControllerTest, NotLiveHasNoRateAndTheLastFrameIsShownWithItsAge) {
    ASSERT_TRUE(controller_->startReceiving());
    for (std::uint64_t n = 1; n <= 4; ++n) {
        publishFrame(n);
        ASSERT_TRUE(framesReach(n));
        clock_.advance(100ms);
    }
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
    EXPECT_GT(controller_->framesPerSecond(), 5);
    EXPECT_FALSE(controller_->frameStaleAge());  // live: the picture is now
    clock_.advance(1500ms);                      // 1.6 s since the last frame
    controller_->checkLink();
    ASSERT_EQ(controller_->lamp(), Lamp::Stale);
    EXPECT_EQ(controller_->framesPerSecond(), 0);
    ASSERT_TRUE(controller_->frameStaleAge());
    EXPECT_EQ(*controller_->frameStaleAge(), 1600ms);
    // Stopped: still an old picture, and no rate.
    controller_->stopReceiving();
    clock_.advance(400ms);
    EXPECT_EQ(controller_->lamp(), Lamp::Waiting);
    EXPECT_EQ(*controller_->frameStaleAge(), 2000ms);
    EXPECT_EQ(controller_->framesPerSecond(), 0);
}

TEST_F(VisionControllerTest, ARestartedRosadIsAskedForFramesAgainWithoutStopAndStart) {
    ASSERT_TRUE(command());  // the status query of connectHub()
    ASSERT_TRUE(controller_->startReceiving());
    ASSERT_TRUE(command());  // Start
    for (std::uint64_t n = 1; n <= 3; ++n)
        publishFrame(n);
    ASSERT_TRUE(framesReach(3));
    publishStatus("streaming", 3, 3);
    ASSERT_TRUE(statusReads("streaming", 3));
    // rosad killed: no frames; the lamp turns Stale, nothing is asked meanwhile.
    clock_.advance(2000ms);
    controller_->checkLink();
    EXPECT_EQ(controller_->lamp(), Lamp::Stale);
    EXPECT_TRUE(noCommand());
    // rosad back: its camera is off and counts from 0 again. The controller asks for frames
    // at the same rate on its own.
    publishStatus("off", 0, 0);
    auto again = command();
    ASSERT_TRUE(again) << "no Start after rosad came back";
    EXPECT_EQ(again->minor, cam::Start);
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(again->payloadText()).at("rate_hz").get<double>(), 10);
    EXPECT_EQ(controller_->restartsAsked(), 1u);
    EXPECT_TRUE(controller_->receiving());
    // Its next statuses, before the first frame, ask no faster than restartEvery().
    publishStatus("off", 0, 0);
    ASSERT_TRUE(statusReads("off", 0));
    EXPECT_TRUE(noCommand());
    clock_.advance(controller_->restartEvery());
    publishStatus("off", 0, 0);
    ASSERT_TRUE(command());
    // Frames again: Live, with the rate of the new frames.
    publishFrame(1);
    ASSERT_TRUE(framesReach(4));
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
}

TEST_F(VisionControllerTest, ACameraAnotherViewerStoppedIsNotStartedAgain) {
    ASSERT_TRUE(command());
    ASSERT_TRUE(controller_->startReceiving());
    ASSERT_TRUE(command());
    for (std::uint64_t n = 1; n <= 3; ++n)
        publishFrame(n);
    ASSERT_TRUE(framesReach(3));
    publishStatus("streaming", 3, 3);
    ASSERT_TRUE(statusReads("streaming", 3));
    clock_.advance(2000ms);
    // Stopped by someone else: the counts stay; this viewer shows it and asks nothing.
    publishStatus("off", 3, 3);
    ASSERT_TRUE(statusReads("off", 3));
    EXPECT_TRUE(noCommand());
    EXPECT_EQ(controller_->restartsAsked(), 0u);
}

TEST_F(VisionControllerTest, AnErrorClearsWhenFramesArriveAgain) {
    ASSERT_TRUE(controller_->startReceiving());
    QSignalSpy cleared(controller_.get(), &VisionController::errorCleared);
    publishFrame(1);
    ASSERT_TRUE(framesReach(1));
    ASSERT_TRUE(fake_.publish(cam::Frame, {'R', 'C'}));
    ASSERT_TRUE(QTest::qWaitFor([&] { return !controller_->lastError().isEmpty(); }, 3000));
    clock_.advance(2000ms);
    controller_->checkLink();
    ASSERT_EQ(controller_->lamp(), Lamp::Stale);
    EXPECT_FALSE(controller_->lastError().isEmpty());  // still true: no good frame since
    publishFrame(2);
    ASSERT_TRUE(framesReach(2));
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
    EXPECT_TRUE(controller_->lastError().isEmpty());
    EXPECT_EQ(cleared.count(), 1);
}

TEST_F(VisionControllerTest, DroppedFramesAreCountedAndAMalformedOneIsShown) {
    ASSERT_TRUE(controller_->startReceiving());
    QSignalSpy errors(controller_.get(), &VisionController::errorOccurred);
    publishFrame(5);
    publishFrame(9);
    ASSERT_TRUE(framesReach(2));
    EXPECT_EQ(controller_->droppedFrames(), 3u);
    ASSERT_TRUE(fake_.publish(cam::Frame, {'R', 'C'}));
    ASSERT_TRUE(QTest::qWaitFor([&] { return errors.count() > 0; }, 3000));
    EXPECT_NE(controller_->lastError().indexOf("Unreadable frame from fake-rover"), -1)
        << controller_->lastError().toStdString();
    EXPECT_EQ(controller_->framesReceived(), 2u);
    EXPECT_EQ(controller_->lastFrame()->header.sequence, 9u);
}

TEST_F(VisionControllerTest, ARateOutOfRangeIsRefusedAndNothingIsSent) {
    ASSERT_TRUE(command());  // the status query of connectHub()
    controller_->setRateHz(0);
    EXPECT_FALSE(controller_->startReceiving());
    EXPECT_NE(controller_->lastError().indexOf("0.1..30"), -1);
    EXPECT_FALSE(controller_->receiving());
    QTest::qWait(200);
    EXPECT_FALSE(fake_.module().tryReceive({msg::CameraCommand, std::nullopt, ""}));
}

TEST_F(VisionControllerTest, ARoverNotOnTheHubIsNamed) {
    controller_->setRover("elsewhere");
    controller_->disconnectHub();
    ASSERT_TRUE(controller_->connectHub());
    EXPECT_FALSE(controller_->startReceiving());
    EXPECT_NE(controller_->lastError().indexOf("'elsewhere'"), -1)
        << controller_->lastError().toStdString();
}

}  // namespace
}  // namespace rosa::vision
