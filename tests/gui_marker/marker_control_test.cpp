// Marker Control as an operator uses it, offscreen: the window's widgets, through the
// controller, to the board simulator on a real pty, directly or hub -> rosad -> pty.
#include <gtest/gtest.h>

#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTest>

#include <sys/stat.h>

#include <fstream>
#include <thread>

#include "marker_window.h"
#include "rosa/hub/server.h"
#include "rosa/marker/simulator.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_marker/marker_module.h"
#include "rosa/testing/paths.h"

namespace rosa::marker_control {
namespace {

using marker::LedState;
using rosa::Led;

const std::string kSecret = "marker-gui-test-secret-0123456789";

bool eventually(const std::function<bool()>& condition, int timeoutMs = 5000) {
    return QTest::qWaitFor(condition, timeoutMs);
}

TEST(MarkerControlSerial, TheWindowDrivesTheBoardAndShowsItsReplies) {
    marker::PtyBoardSimulator board;
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    window.serialMode()->setChecked(true);
    window.portBox()->setCurrentText(QString::fromStdString(board.devicePath()));
    window.baudBox()->setCurrentText("2400");
    QTest::mouseClick(window.connectButton(), Qt::LeftButton);
    ASSERT_TRUE(controller.isConnected()) << controller.lastError().toStdString();
    EXPECT_EQ(window.connectButton()->text(), "Disconnect");
    EXPECT_TRUE(window.statusLabel()->text().contains("Connected"));

    window.levelBox(Led::Middle)->setValue(120);               // spin box
    EXPECT_EQ(window.levelSlider(Led::Middle)->value(), 120);  // the slider follows at once
    window.onBox(Led::Middle)->click();
    ASSERT_TRUE(eventually([&] {
        return board.state()[Led::Middle] == LedState{true, 120};
    })) << controller.lastError().toStdString();
    ASSERT_TRUE(eventually([&] { return controller.pendingRequests() == 0; }));
    EXPECT_TRUE(window.onBox(Led::Middle)->isChecked());
    EXPECT_FALSE(window.onBox(Led::Rear)->isChecked());

    // A slider dragged across the range: the board ends at the last level without being
    // sent every step.
    for (int level = 0; level <= 255; level += 5) {
        window.levelSlider(Led::Front)->setValue(level);
    }
    ASSERT_TRUE(eventually([&] { return board.state()[Led::Front].brightness == 255; }));
    ASSERT_TRUE(eventually([&] { return controller.pendingRequests() == 0; }));
    EXPECT_EQ(window.levelBox(Led::Front)->value(), 255);
    EXPECT_LT(board.commandsAnswered(), 20u);
    EXPECT_FALSE(board.state()[Led::Front].on);  // a level alone never lights it

    QTest::mouseClick(window.connectButton(), Qt::LeftButton);
    EXPECT_FALSE(controller.isConnected());
    EXPECT_FALSE(window.onBox(Led::Middle)->isEnabled());
}

TEST(MarkerControlSerial, AllOffAndEscTurnEveryLedOff) {
    marker::PtyBoardSimulator board;
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    controller.setPort(QString::fromStdString(board.devicePath()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    auto lightTwo = [&] {
        controller.setLedOn(Led::Front, true);
        controller.setLedOn(Led::Rear, true);
        ASSERT_TRUE(eventually(
            [&] { return board.state()[Led::Front].on && board.state()[Led::Rear].on; }));
    };
    lightTwo();
    QTest::mouseClick(window.allOffButton(), Qt::LeftButton);
    ASSERT_TRUE(eventually([&] {
        return !board.state()[Led::Front].on && !board.state()[Led::Middle].on &&
               !board.state()[Led::Rear].on;
    }));
    // Esc, with the keyboard focus in a spin box that would otherwise take the key.
    lightTwo();
    ASSERT_TRUE(eventually([&] { return controller.pendingRequests() == 0; }));
    window.levelBox(Led::Middle)->setFocus();
    QTest::keyClick(window.levelBox(Led::Middle), Qt::Key_Escape);
    ASSERT_TRUE(
        eventually([&] { return !board.state()[Led::Front].on && !board.state()[Led::Rear].on; }));
}

TEST(MarkerControlSerial, ALostBoardsReasonIsShownInTheWindow) {
    auto board = std::make_unique<marker::PtyBoardSimulator>();
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    controller.setPort(QString::fromStdString(board->devicePath()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    EXPECT_EQ(window.lamp()->state(), app_widgets::ConnectionLamp::State::Live);
    board.reset();  // unplugged
    ASSERT_TRUE(eventually([&] { return !controller.boardReachable(); }, 5000));
    EXPECT_TRUE(window.errorLabel()->text().contains("lost"))
        << window.errorLabel()->text().toStdString();
    EXPECT_FALSE(controller.boardProblem().isEmpty());
    EXPECT_TRUE(window.statusLabel()->text().contains(controller.boardProblem()))
        << window.statusLabel()->text().toStdString();
    EXPECT_EQ(window.lamp()->state(), app_widgets::ConnectionLamp::State::Alarm);
    EXPECT_FALSE(window.onBox(Led::Front)->isEnabled());
}

// Issue 22: a lost serial board's long reason is read whole in its space, and the port
// fields above it keep their height.
TEST(MarkerControlSerial, ALostSerialBoardKeepsThePortFieldsAndTheWholeMessage) {
    auto board = std::make_unique<marker::PtyBoardSimulator>();
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    controller.setPort(QString::fromStdString(board->devicePath()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    QTest::qWait(50);
    const QSize before = window.size();
    const int portHeight = window.portBox()->height();
    board.reset();  // unplugged
    ASSERT_TRUE(eventually([&] { return !controller.boardReachable(); }, 5000));
    QTest::qWait(50);
    QLabel* status = window.statusLabel();
    EXPECT_FALSE(status->text().isEmpty());
    EXPECT_LE(status->heightForWidth(status->width()), status->height())
        << "the status is cut: " << status->text().toStdString();
    EXPECT_GE(window.portBox()->height(), window.portBox()->sizeHint().height());
    EXPECT_EQ(window.portBox()->height(), portHeight);
    EXPECT_EQ(window.size(), before);
    QLabel* error = window.errorLabel();
    EXPECT_LE(error->heightForWidth(error->width()), error->height())
        << "the error is cut: " << error->text().toStdString();
}

// Issue 22: "On" at brightness 0 lights nothing, and the window says so.
TEST(MarkerControlSerial, AnLedOnAtLevelZeroIsHinted) {
    marker::PtyBoardSimulator board;
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    controller.setPort(QString::fromStdString(board.devicePath()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    EXPECT_TRUE(window.hintLabel()->text().isEmpty());
    controller.setBrightness(Led::Front, 0);
    controller.setLedOn(Led::Front, true);
    ASSERT_TRUE(eventually([&] { return board.state()[Led::Front] == LedState{true, 0}; }));
    ASSERT_TRUE(eventually([&] { return controller.led(Led::Front) == LedState{true, 0}; }));
    EXPECT_TRUE(controller.hint().contains("Front is on at brightness 0"))
        << controller.hint().toStdString();
    EXPECT_EQ(window.hintLabel()->text(), controller.hint());
    EXPECT_TRUE(window.hintLabel()->isVisible());
    // Raised: the hint goes.
    controller.setBrightness(Led::Front, 90);
    ASSERT_TRUE(eventually([&] { return controller.led(Led::Front) == LedState{true, 90}; }));
    EXPECT_TRUE(controller.hint().isEmpty());
    EXPECT_TRUE(window.hintLabel()->text().isEmpty());
}

// The serial link reports the board's state every poll, changed or not: a board left
// alone is not shown as "not responding" after 1.5 s.
TEST(MarkerControlSerial, AnIdleBoardStaysLive) {
    marker::PtyBoardSimulator board;
    ManualClock clock;  // the freshness's clock; the board is polled on real time
    MarkerController controller(nullptr, &clock);
    controller.setPort(QString::fromStdString(board.devicePath()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    for (int period = 1; period <= 2; ++period) {
        clock.advance(std::chrono::milliseconds(1400));
        ASSERT_TRUE(
            eventually([&] { return controller.stateFreshness().age() == Duration{0}; }, 3000))
            << "no state from the idle board, period " << period;
        EXPECT_TRUE(controller.responding());
    }
    EXPECT_TRUE(controller.statusText().startsWith("Connected to"))
        << controller.statusText().toStdString();
}

TEST(MarkerControlSerial, TheWindowKeepsItsSizeWhateverTheTexts) {
    rosa::testing::TempDir dir;
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    const QSize before = window.size();
    for (int i = 1; i <= 4; ++i) {
        const std::string longPath =
            (dir.path() / std::string(static_cast<std::size_t>(60 * i), 'x')).string();
        window.portBox()->setCurrentText(QString::fromStdString(longPath));
        QTest::mouseClick(window.connectButton(), Qt::LeftButton);
        ASSERT_FALSE(controller.isConnected());
        QTest::qWait(20);
        EXPECT_EQ(window.size(), before) << "after error " << i;
    }
    EXPECT_TRUE(window.errorLabel()->text().contains("xxx"));
    EXPECT_TRUE(window.statusLabel()->text().startsWith("Not connected"));
    EXPECT_LE(window.frameGeometry().height(), 800);
    EXPECT_LE(window.frameGeometry().width(), 1280);
}

TEST(MarkerControlSerial, TheConnectionIsRememberedBetweenRuns) {
    QStandardPaths::setTestModeEnabled(true);
    const QString file =
        QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation) + "/marker-test.ini";
    QFile::remove(file);
    marker::PtyBoardSimulator board;
    {
        QSettings store(file, QSettings::IniFormat);
        MarkerController controller;
        controller.rememberIn(&store);
        controller.setPort(QString::fromStdString(board.devicePath()));
        controller.setHubPort(5999);
        ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    }
    QSettings store(file, QSettings::IniFormat);
    MarkerController next;
    next.load(store);
    EXPECT_EQ(next.port(), QString::fromStdString(board.devicePath()));
    EXPECT_EQ(next.hubPort(), 5999);
    EXPECT_EQ(next.mode(), MarkerController::Mode::Serial);
    MarkerWindow window(next);  // and the window offers it
    EXPECT_EQ(window.portBox()->currentText(), QString::fromStdString(board.devicePath()));
    QFile::remove(file);
}

TEST(MarkerControlSerial, AWrongPortIsShownAndNothingIsConnected) {
    rosa::testing::TempDir dir;
    MarkerController controller;
    MarkerWindow window(controller);
    window.portBox()->setCurrentText(QString::fromStdString((dir.path() / "none").string()));
    QTest::mouseClick(window.connectButton(), Qt::LeftButton);
    EXPECT_FALSE(controller.isConnected());
    EXPECT_TRUE(controller.lastError().contains("none")) << controller.lastError().toStdString();
    EXPECT_EQ(window.connectButton()->text(), "Connect");
}

// The whole chain of issue 4: Marker Control -> hub -> rosad -> pty -> simulator.
class MarkerControlThroughHub : public ::testing::Test {
  protected:
    void SetUp() override {
        hub::ServerOptions options;
        options.secret = kSecret;
        server_ = std::make_unique<hub::Server>(options);
        server_->start();
        secretPath_ = dir_.path() / "hub.secret";
        std::ofstream(secretPath_) << kSecret << "\n";
        ::chmod(secretPath_.c_str(), 0600);

        rosad::DaemonConfig config;
        config.hub = {"127.0.0.1", server_->port()};
        config.modules = {{"marker", {{"port", board_.devicePath()}}}};
        daemon_ = std::make_unique<rosad::Daemon>(config, kSecret);
        daemon_->addModule(rosad_marker::makeMarkerModule());
        loop_ = std::thread([this] { daemon_->run(); });
        ASSERT_TRUE(eventually([&] { return daemon_->running(); }));
    }
    void TearDown() override { stopDaemon(); }
    void stopDaemon() {
        if (!loop_.joinable()) {
            return;
        }
        daemon_->requestStop();
        loop_.join();
    }
    void fillHub(MarkerWindow& window, const std::string& secretFile) {
        window.hubMode()->setChecked(true);
        window.hubHostEdit()->setText("127.0.0.1");
        window.hubPortBox()->setValue(server_->port());
        window.secretEdit()->setText(QString::fromStdString(secretFile));
    }

    rosa::testing::TempDir dir_;
    std::filesystem::path secretPath_;
    marker::PtyBoardSimulator board_;
    std::unique_ptr<hub::Server> server_;
    std::unique_ptr<rosad::Daemon> daemon_;
    std::thread loop_;
};

TEST_F(MarkerControlThroughHub, TheSameBoardThroughRosad) {
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    fillHub(window, secretPath_.string());
    QTest::mouseClick(window.connectButton(), Qt::LeftButton);
    ASSERT_TRUE(controller.isConnected()) << controller.lastError().toStdString();
    ASSERT_TRUE(eventually([&] { return controller.boardReachable(); }));
    EXPECT_TRUE(controller.lastError().isEmpty()) << controller.lastError().toStdString();
    EXPECT_TRUE(window.statusLabel()->text().contains("rosad"))
        << window.statusLabel()->text().toStdString();
    EXPECT_TRUE(window.statusLabel()->text().contains(QString::fromStdString(board_.devicePath())));

    window.levelSlider(Led::Rear)->setValue(60);
    window.onBox(Led::Rear)->click();
    window.onBox(Led::Front)->click();
    ASSERT_TRUE(eventually([&] {
        return board_.state()[Led::Rear] == LedState{true, 60} && board_.state()[Led::Front].on;
    }));
    ASSERT_TRUE(eventually([&] { return controller.pendingRequests() == 0; }));
    EXPECT_TRUE(window.onBox(Led::Front)->isChecked());
    window.onBox(Led::Front)->click();  // and off again
    ASSERT_TRUE(eventually([&] { return !board_.state()[Led::Front].on; }));
    ASSERT_TRUE(eventually([&] { return controller.pendingRequests() == 0; }));

    // The state read back from the board through rosad is what the window shows.
    controller.refresh();
    ASSERT_TRUE(eventually([&] { return controller.pendingRequests() == 0; }));
    EXPECT_EQ(controller.state(), board_.state());
    EXPECT_TRUE(window.onBox(Led::Rear)->isChecked());
    EXPECT_FALSE(window.onBox(Led::Front)->isChecked());
    EXPECT_EQ(window.levelBox(Led::Rear)->value(), 60);
}

// Issue 11: rosad gone, the window must not keep "Connected" and the old LED states live.
TEST_F(MarkerControlThroughHub, RosadGoneShowsNotRespondingAndDisablesTheLeds) {
    MarkerController controller;
    MarkerWindow window(controller);
    window.show();
    fillHub(window, secretPath_.string());
    QTest::mouseClick(window.connectButton(), Qt::LeftButton);
    ASSERT_TRUE(controller.isConnected()) << controller.lastError().toStdString();
    ASSERT_TRUE(eventually([&] { return controller.responding(); }));
    controller.setLedOn(Led::Front, true);
    ASSERT_TRUE(eventually([&] { return controller.led(Led::Front).on; }));
    EXPECT_TRUE(window.onBox(Led::Front)->isEnabled());
    EXPECT_EQ(window.lamp()->state(), app_widgets::ConnectionLamp::State::Live);

    stopDaemon();
    QElapsedTimer since;
    since.start();
    ASSERT_TRUE(eventually([&] { return !window.onBox(Led::Front)->isEnabled(); }, 3000));
    EXPECT_LT(since.elapsed(), 2500);  // the 1 s period plus its 0.5 s grace, and a tick
    EXPECT_TRUE(window.statusLabel()->text().contains("rosad not responding"))
        << window.statusLabel()->text().toStdString();
    EXPECT_EQ(window.lamp()->state(), app_widgets::ConnectionLamp::State::Alarm);
    EXPECT_TRUE(window.windowTitle().contains("NOT RESPONDING"));
    EXPECT_FALSE(controller.responding());
    EXPECT_TRUE(window.errorLabel()->text().contains("is rosad running"))
        << window.errorLabel()->text().toStdString();
}

TEST_F(MarkerControlThroughHub, StalenessFollowsTheInjectedClock) {
    ManualClock clock;
    MarkerController controller(nullptr, &clock);
    controller.setMode(MarkerController::Mode::Hub);
    controller.setHubPort(server_->port());
    controller.setSecretFile(QString::fromStdString(secretPath_.string()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    ASSERT_TRUE(eventually([&] { return controller.boardReachable(); }));
    EXPECT_EQ(controller.stateFreshness().limit(), std::chrono::milliseconds(1500));
    clock.advance(std::chrono::milliseconds(1400));
    controller.checkFreshness();
    EXPECT_TRUE(controller.responding());
    clock.advance(std::chrono::milliseconds(200));
    controller.checkFreshness();
    EXPECT_FALSE(controller.responding());
    ASSERT_TRUE(controller.staleAge());
    EXPECT_EQ(*controller.staleAge(), std::chrono::milliseconds(1600));
    EXPECT_TRUE(controller.statusText().contains("1.6 s")) << controller.statusText().toStdString();
    // rosad publishes again within its period: live again.
    ASSERT_TRUE(eventually([&] { return controller.responding(); }, 3000));
}

// Issue 22: after recovery the old red error goes; it never stands beside a green lamp.
TEST_F(MarkerControlThroughHub, AnOldErrorClearsWhenTheBoardRespondsAgain) {
    ManualClock clock;
    MarkerController controller(nullptr, &clock);
    MarkerWindow window(controller);
    window.show();
    controller.setMode(MarkerController::Mode::Hub);
    controller.setHubPort(server_->port());
    controller.setSecretFile(QString::fromStdString(secretPath_.string()));
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    ASSERT_TRUE(eventually([&] { return controller.responding(); }));
    clock.advance(std::chrono::milliseconds(1600));
    controller.checkFreshness();
    ASSERT_FALSE(controller.responding());
    EXPECT_FALSE(controller.lastError().isEmpty());
    EXPECT_FALSE(window.errorLabel()->text().isEmpty());
    EXPECT_EQ(window.lamp()->state(), app_widgets::ConnectionLamp::State::Alarm);
    // rosad publishes again within its period: live, and the error is gone.
    ASSERT_TRUE(eventually([&] { return controller.responding(); }, 3000));
    EXPECT_EQ(window.lamp()->state(), app_widgets::ConnectionLamp::State::Live);
    EXPECT_TRUE(controller.lastError().isEmpty()) << controller.lastError().toStdString();
    EXPECT_TRUE(window.errorLabel()->text().isEmpty()) << window.errorLabel()->text().toStdString();
}

TEST_F(MarkerControlThroughHub, FindsRosadByItsServiceWhenNoNameIsGiven) {
    MarkerController controller;
    controller.setMode(MarkerController::Mode::Hub);
    controller.setHubPort(server_->port());
    controller.setSecretFile(QString::fromStdString(secretPath_.string()));
    controller.setTarget("");
    ASSERT_TRUE(controller.connectBoard()) << controller.lastError().toStdString();
    EXPECT_TRUE(controller.location().startsWith("rosad"));
    controller.setLedOn(Led::Middle, true);
    ASSERT_TRUE(eventually([&] { return board_.state()[Led::Middle].on; }));
}

TEST_F(MarkerControlThroughHub, AWrongSecretIsRefusedWithAClearMessage) {
    const auto wrong = dir_.path() / "wrong.secret";
    std::ofstream(wrong) << "this-is-not-the-deployment-secret\n";
    ::chmod(wrong.c_str(), 0600);
    MarkerController controller;
    MarkerWindow window(controller);
    fillHub(window, wrong.string());
    QTest::mouseClick(window.connectButton(), Qt::LeftButton);
    EXPECT_FALSE(controller.isConnected());
    EXPECT_TRUE(controller.lastError().contains("hub")) << controller.lastError().toStdString();
    EXPECT_EQ(board_.state(), marker::BoardState{});
}

}  // namespace
}  // namespace rosa::marker_control
