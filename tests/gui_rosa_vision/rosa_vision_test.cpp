// ROSA Vision as an operator uses it, offscreen, end to end: the window and its controller
// -> the hub -> rosad (the camera module on the simulated rover camera, the mobility
// module on the simulated tracks for the odometry) and the frames back, shown and stored.
#include <gtest/gtest.h>

#include <QCheckBox>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTest>

#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "rosa/core/atomic_file.h"
#include "rosa/hub/server.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_camera/camera_module.h"
#include "rosa/rosad_mobility/mobility_module.h"
#include "rosa/testing/paths.h"
#include "vision_window.h"

namespace rosa::vision {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using State = app_widgets::ConnectionLamp::State;

const std::string kSecret = "vision-gui-test-secret-0123456789";

bool eventually(const std::function<bool()>& condition, int timeoutMs = 8000) {
    return QTest::qWaitFor(condition, timeoutMs);
}

class RosaVisionTest : public ::testing::Test {
  protected:
    void SetUp() override {
        secretPath_ = dir_.path() / "hub.secret";
        { std::ofstream(secretPath_) << kSecret; }
        ::chmod(secretPath_.c_str(), 0600);
        startHub(0);
        startRosad();
        settings_ = std::make_unique<QSettings>(
            QString::fromStdString((dir_.path() / "vision.ini").string()), QSettings::IniFormat);
    }

    void startRosad() {
        rosad::DaemonConfig config;
        config.hub = {"127.0.0.1", port_};
        config.simulate = true;
        config.modules = {{"camera", {{"status_period_ms", 200}, {"retry_ms", 100}}}};
        daemon_ = std::make_unique<rosad::Daemon>(config, kSecret);
        daemon_->addModule(rosad_mobility::makeMobilityModule());
        rosad_camera::CameraModuleOptions camera{config.hub, kSecret, "rosad", {}};
        rosad::SimulatedRover& world = daemon_->simulatedRover();
        auto faults = faults_;
        camera.source = [&world, faults] {
            return rosad_camera::withFaults(rosad_camera::makeSimulatedSource(world), faults);
        };
        daemon_->addModule(rosad_camera::makeCameraModule(camera));
        loop_ = std::thread([this] { daemon_->run(); });
        ASSERT_TRUE(eventually([&] { return daemon_->running(); }));
    }

    void TearDown() override {
        window_.reset();
        controller_.reset();
        if (daemon_) {
            daemon_->requestStop();
            loop_.join();
        }
    }

    void startHub(std::uint16_t port) {
        hub::ServerOptions options;
        options.listen = {"127.0.0.1", port};
        options.secret = kSecret;
        server_ = std::make_unique<hub::Server>(options);
        server_->start();
        port_ = server_->port();
    }

    // A window as the operator opens it, connected and receiving at `rateHz`.
    void openAndStart(double rateHz = 10) {
        controller_ = std::make_unique<VisionController>(nullptr, settings_.get());
        controller_->setRateHz(rateHz);
        window_ = std::make_unique<VisionWindow>(*controller_);
        window_->show();
        window_->hubHostEdit()->setText("127.0.0.1");
        window_->hubPortBox()->setValue(port_);
        window_->secretEdit()->setText(QString::fromStdString(secretPath_.string()));
        window_->connectButton()->click();
        ASSERT_TRUE(controller_->isConnected()) << controller_->lastError().toStdString();
        ASSERT_TRUE(window_->startButton()->isEnabled());
        window_->startButton()->click();
        ASSERT_TRUE(controller_->receiving()) << controller_->lastError().toStdString();
    }

    void storeIn(const fs::path& folder, const QString& base = "image") {
        window_->folderEdit()->setText(QString::fromStdString(folder.string()));
        window_->baseEdit()->setText(base);
        window_->storeBox()->setChecked(true);
    }

    // The picture shown is grey (an old frame), and the frame line says how old it is.
    void expectGreyedWithItsAge() {
        EXPECT_TRUE(window_->imageLabel()->property("stale").toBool());
        EXPECT_TRUE(window_->frameInfoLabel()->property("stale").toBool());
        EXPECT_NE(window_->frameInfoLabel()->text().indexOf(" old)"), -1)
            << window_->frameInfoLabel()->text().toStdString();
        const QImage shown = window_->imageLabel()->pixmap(Qt::ReturnByValue).toImage();
        ASSERT_FALSE(shown.isNull());
        int coloured = 0;
        for (int y = 0; y < shown.height(); y += 4)
            for (int x = 0; x < shown.width(); x += 4) {
                const QColor c = shown.pixelColor(x, y);
                if (std::max({c.red(), c.green(), c.blue()}) -
                        std::min({c.red(), c.green(), c.blue()}) >
                    12)
                    ++coloured;
            }
        EXPECT_EQ(coloured, 0) << "the old frame is still in colour";
    }

    bool framesCome(std::uint64_t more = 3) {
        const std::uint64_t target = controller_->framesReceived() + more;
        return eventually([&] { return controller_->framesReceived() >= target; });
    }

    testing::TempDir dir_;
    fs::path secretPath_;
    std::unique_ptr<hub::Server> server_;
    std::uint16_t port_ = 0;
    std::shared_ptr<rosad_camera::CameraFaults> faults_ =
        std::make_shared<rosad_camera::CameraFaults>();
    std::unique_ptr<rosad::Daemon> daemon_;
    std::thread loop_;
    std::unique_ptr<QSettings> settings_;
    std::unique_ptr<VisionController> controller_;
    std::unique_ptr<VisionWindow> window_;
};

TEST_F(RosaVisionTest, TheWindowShowsTheSimulatedRoverCameraWithItsPoseAndFigures) {
    openAndStart(10);
    ASSERT_TRUE(framesCome(8));
    EXPECT_EQ(window_->lamp()->state(), State::Live);
    EXPECT_EQ(controller_->lamp(), Lamp::Live);
    // The picture itself: a 640x480 JPEG of the rover's view, shown scaled in the label.
    const auto& frame = controller_->lastFrame();
    ASSERT_TRUE(frame);
    QImage image;
    ASSERT_TRUE(
        image.loadFromData(frame->jpeg.data(), static_cast<int>(frame->jpeg.size()), "JPG"));
    EXPECT_EQ(image.size(), QSize(640, 480));
    // Sky on top, regolith below (the simulated world, not a blank frame).
    const QColor sky = image.pixelColor(320, 10), ground = image.pixelColor(320, 470);
    EXPECT_GT(sky.blue(), ground.blue() + 20);
    EXPECT_GT(ground.red(), ground.blue() + 30);
    EXPECT_FALSE(window_->imageLabel()->pixmap(Qt::ReturnByValue).isNull());
    // The odometry pose at capture (the mobility module's; the simulated rover starts at
    // its configured pose) and the capture time are shown.
    EXPECT_TRUE(frame->header.pose.valid);
    EXPECT_NE(window_->frameInfoLabel()->text().indexOf("heading"), -1)
        << window_->frameInfoLabel()->text().toStdString();
    EXPECT_NE(window_->frameInfoLabel()->text().indexOf("UTC"), -1);
    // Figures: the rate asked for, a latency well under a second, nothing dropped locally.
    EXPECT_GT(controller_->framesPerSecond(), 4);
    EXPECT_LT(controller_->framesPerSecond(), 16);
    ASSERT_TRUE(controller_->latencyMs());
    EXPECT_GE(*controller_->latencyMs(), 0);
    EXPECT_LT(*controller_->latencyMs(), 1000);
    EXPECT_NE(window_->figuresLabel()->text().indexOf("fps"), -1);
    EXPECT_NE(window_->cameraLabel()->text().indexOf("simulated rover camera"), -1)
        << window_->cameraLabel()->text().toStdString();
    // Show off: no picture, frames still counted.
    window_->showButton()->setChecked(false);
    EXPECT_TRUE(window_->imageLabel()->pixmap(Qt::ReturnByValue).isNull());
    ASSERT_TRUE(framesCome(2));
    EXPECT_NE(window_->frameInfoLabel()->text().indexOf(
                  QString("#%1 ").arg(controller_->lastFrame()->header.sequence)),
              -1);  // the frame's data still follow
    // Stop turns the rover's camera off.
    window_->stopButton()->click();
    EXPECT_FALSE(controller_->receiving());
    ASSERT_TRUE(eventually([&] {
        return controller_->cameraStatus() && controller_->cameraStatus()->state == "off";
    }));
}

TEST_F(RosaVisionTest, StoredImagesAreNumberedAndASecondRunContinuesTheNumbers) {
    const fs::path folder = dir_.path() / "images";
    fs::create_directory(folder);
    openAndStart(15);
    storeIn(folder, "rover");
    ASSERT_TRUE(eventually([&] { return controller_->framesStored() >= 3; }));
    window_->storeBox()->setChecked(false);
    const std::uint64_t firstRun = controller_->framesStored();
    for (std::uint64_t n = 0; n < firstRun; ++n) {
        QImage stored;
        EXPECT_TRUE(stored.load(
            QString::fromStdString((folder / ("rover" + std::to_string(n) + ".jpg")).string())))
            << n;
    }
    window_.reset();
    controller_.reset();

    // A second run (a new window, the settings remembered) continues after the highest.
    openAndStart(15);
    EXPECT_EQ(window_->folderEdit()->text().toStdString(), folder.string());
    EXPECT_EQ(window_->baseEdit()->text(), "rover");
    window_->storeBox()->setChecked(true);
    ASSERT_TRUE(eventually([&] { return controller_->framesStored() >= 2; }));
    EXPECT_EQ(controller_->lastStoredPath().toStdString().find(folder.string()), 0u);
    window_->storeBox()->setChecked(false);
    const std::uint64_t total = firstRun + controller_->framesStored();
    for (std::uint64_t n = 0; n < total; ++n)
        EXPECT_TRUE(fs::exists(folder / ("rover" + std::to_string(n) + ".jpg"))) << n;
    EXPECT_FALSE(fs::exists(folder / ("rover" + std::to_string(total) + ".jpg")));
    std::size_t files = 0;
    for (const auto& entry : fs::directory_iterator(folder)) {
        (void)entry;
        ++files;
    }
    EXPECT_EQ(files, total);  // no temporary left behind
}

TEST_F(RosaVisionTest, AReadOnlyFolderIsShownAndReceivingGoesOn) {
    const fs::path folder = dir_.path() / "readonly";
    fs::create_directory(folder);
    bool mounted = false;
    if (::geteuid() == 0) {
        mounted = ::mount("tmpfs", folder.c_str(), "tmpfs", MS_RDONLY, "size=64k") == 0;
        if (!mounted)
            GTEST_SKIP() << "root without mount rights: no read-only folder to be had";
    } else {
        fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
    }
    openAndStart(15);
    storeIn(folder);
    ASSERT_TRUE(framesCome(4));
    EXPECT_EQ(controller_->framesStored(), 0u);
    EXPECT_NE(controller_->storeError().indexOf("Not stored"), -1);
    EXPECT_NE(window_->storeLabel()->text().indexOf("Not stored"), -1)
        << window_->storeLabel()->text().toStdString();
    EXPECT_EQ(controller_->lamp(), Lamp::Live);  // receiving goes on
    // Writable again: storing resumes and the error clears.
    if (mounted)
        ::umount(folder.c_str());
    fs::permissions(folder, fs::perms::owner_all);
    ASSERT_TRUE(eventually([&] { return controller_->framesStored() >= 1; }));
    EXPECT_TRUE(controller_->storeError().isEmpty());
    EXPECT_TRUE(fs::exists(folder / "image0.jpg"));
}

TEST_F(RosaVisionTest, ALinkDroppedAndRestoredMidStreamShowsAndRecovers) {
    openAndStart(15);
    ASSERT_TRUE(framesCome(5));
    const std::uint64_t before = controller_->framesReceived();
    const std::uint64_t lastSequence = controller_->lastFrame()->header.sequence;
    server_.reset();  // the hub goes away: both links drop
    ASSERT_TRUE(eventually([&] { return controller_->lamp() == Lamp::Lost; }));
    EXPECT_EQ(window_->lamp()->state(), State::Alarm);
    // What is true now: no stream, so no rate; the last frame greyed with its age.
    EXPECT_EQ(controller_->framesPerSecond(), 0);
    EXPECT_EQ(window_->figuresLabel()->text().indexOf("fps"), -1)
        << window_->figuresLabel()->text().toStdString();
    EXPECT_NE(window_->figuresLabel()->text().indexOf("HUB LOST"), -1);
    expectGreyedWithItsAge();
    ASSERT_TRUE(eventually([&] { return daemon_->linkState() != hub::LinkState::Connected; }));
    startHub(port_);
    ASSERT_TRUE(eventually([&] { return controller_->lamp() == Lamp::Live; }, 15000))
        << toString(controller_->lamp());
    ASSERT_TRUE(framesCome(5));
    EXPECT_GE(controller_->framesReceived(), before + 5);
    EXPECT_EQ(window_->lamp()->state(), State::Live);
    // The stream goes on where the camera is now: later frames, fresh ones (frames taken
    // while the link was down are lost, never delivered late as a backlog).
    EXPECT_GT(controller_->lastFrame()->header.sequence, lastSequence + 5);
    ASSERT_TRUE(controller_->latencyMs());
    EXPECT_LT(*controller_->latencyMs(), 1000);
}

TEST_F(RosaVisionTest, ACameraThatFailsMidStreamIsShownStaleAndComesBack) {
    openAndStart(15);
    ASSERT_TRUE(framesCome(3));
    faults_->unplugged = true;
    ASSERT_TRUE(eventually([&] {
        return controller_->cameraStatus() && controller_->cameraStatus()->state == "failed";
    }));
    EXPECT_NE(window_->cameraLabel()->text().indexOf("unplugged"), -1)
        << window_->cameraLabel()->text().toStdString();
    ASSERT_TRUE(eventually([&] { return controller_->lamp() == Lamp::Stale; }));
    EXPECT_EQ(window_->lamp()->state(), State::Alarm);
    faults_->unplugged = false;
    ASSERT_TRUE(eventually([&] { return controller_->lamp() == Lamp::Live; }));
    ASSERT_TRUE(framesCome(3));
    EXPECT_EQ(controller_->cameraStatus()->state, "streaming");
}

TEST_F(RosaVisionTest, RosadKilledGreysTheFrameAndItsReturnResumesTheStreamUnasked) {
    openAndStart(15);
    ASSERT_TRUE(framesCome(5));
    EXPECT_FALSE(window_->imageLabel()->property("stale").toBool());
    // rosad killed (its hub link closes; the hub stays).
    daemon_->requestStop();
    loop_.join();
    daemon_.reset();
    ASSERT_TRUE(eventually([&] { return controller_->lamp() == Lamp::Stale; }));
    EXPECT_EQ(controller_->framesPerSecond(), 0);
    EXPECT_EQ(window_->figuresLabel()->text().indexOf("fps"), -1)
        << window_->figuresLabel()->text().toStdString();
    EXPECT_NE(window_->figuresLabel()->text().indexOf("no frame for"), -1);
    expectGreyedWithItsAge();
    EXPECT_NE(window_->cameraLabel()->text().indexOf("last known"), -1);
    // rosad back: frames come again without Stop and Start.
    startRosad();
    ASSERT_TRUE(eventually([&] { return controller_->lamp() == Lamp::Live; }, 15000))
        << toString(controller_->lamp());
    ASSERT_TRUE(framesCome(3));
    EXPECT_TRUE(controller_->receiving());
    EXPECT_GE(controller_->restartsAsked(), 1u);
    EXPECT_FALSE(window_->imageLabel()->property("stale").toBool());
    EXPECT_NE(window_->figuresLabel()->text().indexOf("fps"), -1);
}

TEST_F(RosaVisionTest, TheWindowFitsA1280x800ScreenAndTheFolderIsReadWhole) {
    controller_ = std::make_unique<VisionController>(nullptr, settings_.get());
    window_ = std::make_unique<VisionWindow>(*controller_);
    // 800 less a title bar and a panel.
    EXPECT_LE(window_->sizeHint().height(), 740) << window_->sizeHint().height();
    EXPECT_LE(window_->minimumSizeHint().height(), 740);
    EXPECT_LE(window_->sizeHint().width(), 1280);
    window_->resize(window_->sizeHint());
    window_->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window_.get()));
    const QString folder = "/home/operator/rosa/missions/2026-12-24-line/rover-camera/images";
    window_->folderEdit()->setText(folder);
    QLineEdit* edit = window_->folderEdit();
    const int room =
        edit->contentsRect().width() - edit->textMargins().left() - edit->textMargins().right() - 8;
    EXPECT_GE(room, edit->fontMetrics().horizontalAdvance(folder))
        << "the folder field cuts the path: " << edit->width() << " px wide";
    EXPECT_EQ(edit->toolTip(), folder);
}

TEST_F(RosaVisionTest, SettingsAreRemembered) {
    {
        VisionController first(nullptr, settings_.get());
        first.setHubHost("10.0.0.7");
        first.setHubPort(5601);
        first.setSecretFile("/etc/rosa/hub.secret");
        first.setImageBase("crater");
        first.setStoreFolder("/data/images");
        first.setStoreImages(true);
        first.setRateHz(7.5);
        first.setShow(false);
    }
    VisionController second(nullptr, settings_.get());
    EXPECT_EQ(second.hubHost(), "10.0.0.7");
    EXPECT_EQ(second.hubPort(), 5601);
    EXPECT_EQ(second.secretFile(), "/etc/rosa/hub.secret");
    EXPECT_EQ(second.imageBase(), "crater");
    EXPECT_EQ(second.storeFolder(), "/data/images");
    EXPECT_TRUE(second.storeImages());
    EXPECT_DOUBLE_EQ(second.rateHz(), 7.5);
    EXPECT_FALSE(second.show());
}

TEST_F(RosaVisionTest, ConnectingWithoutASecretFileSaysSo) {
    controller_ = std::make_unique<VisionController>(nullptr, settings_.get());
    window_ = std::make_unique<VisionWindow>(*controller_);
    window_->hubPortBox()->setValue(port_);
    window_->secretEdit()->setText("");
    window_->connectButton()->click();
    EXPECT_FALSE(controller_->isConnected());
    EXPECT_NE(window_->errorLabel()->text().indexOf("secret file"), -1);
    EXPECT_FALSE(window_->startButton()->isEnabled());
}

}  // namespace
}  // namespace rosa::vision
