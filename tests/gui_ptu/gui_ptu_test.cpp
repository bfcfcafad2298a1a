// PTU Control driven offscreen against the simulator over a real pty: the controller on its
// own, and the panel (the window's view) through its widgets.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <QComboBox>
#include <QDial>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTest>

#include <cmath>
#include <limits>

#include "rosa/app_widgets/status_widgets.h"
#include "rosa/core/clock.h"
#include "rosa/ptu/simulator.h"
#include "rosa/ptu_control/ptu_controller.h"
#include "rosa/ptu_widgets/ptu_panel.h"
#include "rosa/testing/paths.h"

namespace rosa::ptu {
namespace {

using State = PtuController::State;

constexpr int kWaitMs = 5000;

class PtuGui : public ::testing::Test {
  protected:
    PtuGui()
        : settings_(QString::fromStdString((dir_.path() / "settings.ini").string()),
                    QSettings::IniFormat),
          link_(dir_.path() / "ptu") {
        SimulatorConfig config;
        config.resetSeconds = 10.0;
        config_ = config;
        sim_ = std::make_unique<Simulator>(config_, clock_, link_);
    }
    QString link() const { return QString::fromStdString(link_.string()); }
    long degToPositions(double deg) const { return std::lround(deg * 3600.0 / 46.2857); }

    rosa::testing::TempDir dir_;
    QSettings settings_;
    std::filesystem::path link_;
    ScaledClock clock_{40.0};
    SimulatorConfig config_;
    std::unique_ptr<Simulator> sim_;
};

TEST_F(PtuGui, ControllerConnectsMovesAndRemembersThePort) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    EXPECT_EQ(controller.state(), State::Disconnected);
    controller.connectTo(link());
    EXPECT_EQ(controller.state(), State::Connecting);
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    EXPECT_EQ(settings_.value("ptu/lastPort").toString(), link());
    EXPECT_DOUBLE_EQ(controller.info().pan.arcsecPerPosition, 46.2857);
    EXPECT_LE(controller.panRange().max, 160.0);

    controller.moveTo(12.5, -4.0);
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(controller.panDeg() - 12.5) < 0.0065 && !controller.moving(),
                             kWaitMs);
    EXPECT_NEAR(controller.tiltDeg(), -4.0, 0.0065);
    EXPECT_EQ(sim_->state().panTarget, degToPositions(12.5));

    PtuController second(nullptr, &settings_);
    EXPECT_EQ(second.lastPort(), link());
}

TEST_F(PtuGui, ControllerRefusesOutOfLimitMovesAndNothingMoves) {
    PtuController controller(nullptr, &settings_);
    QSignalSpy errors(&controller, &PtuController::errorOccurred);
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    const long served = sim_->state().commandsServed;
    controller.moveTo(170.0, 0.0);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, kWaitMs);
    EXPECT_THAT(errors.at(0).at(0).toString().toStdString(),
                ::testing::HasSubstr("nothing was sent"));
    EXPECT_EQ(sim_->state().panTarget, 0);
    EXPECT_EQ(sim_->state().tiltTarget, 0);
    (void)served;
}

TEST_F(PtuGui, ControllerSaysWhenThePortIsWrong) {
    PtuController controller(nullptr, &settings_);
    QSignalSpy errors(&controller, &PtuController::errorOccurred);
    controller.connectTo(QString::fromStdString((dir_.path() / "nothing-here").string()));
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, kWaitMs);
    EXPECT_EQ(controller.state(), State::Disconnected);
    EXPECT_THAT(errors.at(0).at(0).toString().toStdString(), ::testing::HasSubstr("nothing-here"));
    EXPECT_TRUE(
        settings_.value("ptu/lastPort").toString().isEmpty());  // only a port that worked is kept
}

TEST_F(PtuGui, ControllerShowsTheLostLinkAndComesBack) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    sim_.reset();  // unplugged
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Lost, kWaitMs);
    sim_ = std::make_unique<Simulator>(config_, clock_, link_);
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    controller.moveTo(-2.0, std::nullopt);
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(controller.panDeg() + 2.0) < 0.0065, kWaitMs);
}

TEST_F(PtuGui, PanelDrivesThePtuThroughItsWidgets) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    PtuPanel panel(&controller);
    panel.resize(940, 560);
    panel.show();
    EXPECT_FALSE(panel.panSpin()->isEnabled());  // nothing to drive before connecting
    EXPECT_FALSE(panel.sendButton()->isEnabled());

    panel.portBox()->setCurrentText(link());
    QTest::mouseClick(panel.connectButton(), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    EXPECT_THAT(panel.stateLabel()->text().toStdString(), ::testing::HasSubstr("Connected"));
    EXPECT_EQ(panel.connectButton()->text(), "Disconnect");
    EXPECT_TRUE(panel.panSpin()->isEnabled());
    // The spin boxes take what is typed (the controller refuses what the unit does not
    // allow, issue 22); the dials turn within the unit's range; 0.01° steps.
    EXPECT_GT(panel.panSpin()->maximum(), controller.panRange().max + 100);
    EXPECT_NEAR(panel.panDial()->maximum(), std::floor(controller.panRange().max), 0.5);
    EXPECT_NEAR(panel.tiltDial()->minimum(), std::ceil(controller.tiltRange().min), 0.5);
    EXPECT_EQ(panel.panSpin()->decimals(), 2);

    // Command window: a raw query and its reply.
    panel.commandEdit()->setText("PR");
    QTest::mouseClick(panel.sendButton(), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(panel.commandLog()->toPlainText().contains("< * 46.2857"), kWaitMs);
    EXPECT_TRUE(panel.commandLog()->toPlainText().contains("> PR"));
    panel.commandEdit()->setText("PP99999");
    QTest::keyClick(panel.commandEdit(), Qt::Key_Return);
    QTRY_VERIFY_WITH_TIMEOUT(
        panel.commandLog()->toPlainText().contains("! Maximum allowable Pan position"), kWaitMs);
    EXPECT_EQ(sim_->state().panTarget, 0);

    // Spin box: precise target.
    panel.panSpin()->setValue(21.37);
    QTRY_VERIFY_WITH_TIMEOUT(sim_->state().panTarget == degToPositions(21.37), kWaitMs);
    EXPECT_EQ(panel.panDial()->value(), 21);
    QTRY_VERIFY_WITH_TIMEOUT(panel.panReadback()->text() == "21.37°", kWaitMs);

    // Dial: whole degrees.
    panel.tiltDial()->setValue(-7);
    QTRY_VERIFY_WITH_TIMEOUT(sim_->state().tiltTarget == degToPositions(-7.0), kWaitMs);
    EXPECT_NEAR(panel.tiltSpin()->value(), -7.0, 0.011);  // the nearest step: -6.994°
    QTRY_VERIFY_WITH_TIMEOUT(panel.tiltReadback()->text() == "-6.99°", kWaitMs);

    // Reset: the sequence runs, the axes come home.
    QTest::mouseClick(panel.resetButton(), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(sim_->state().resets == 1, kWaitMs);
    QTRY_VERIFY_WITH_TIMEOUT(panel.commandLog()->toPlainText().contains("reset done"), kWaitMs);
    QTRY_VERIFY_WITH_TIMEOUT(panel.panReadback()->text() == "0.00°", kWaitMs);

    QTest::mouseClick(panel.connectButton(), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Disconnected, kWaitMs);
    EXPECT_FALSE(panel.resetButton()->isEnabled());
}

// Issue 22: 200 typed in the pan box is 200, refused with the range, and never sent; it
// never becomes 20.00 nor moves the PTU there.
TEST_F(PtuGui, ATypedPositionOutOfRangeIsRefusedWithTheRangeAndNothingMoves) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    PtuPanel panel(&controller);
    panel.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&panel));
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    QTRY_VERIFY_WITH_TIMEOUT(panel.panReadback()->text() == "0.00°", kWaitMs);
    QSignalSpy errors(&controller, &PtuController::errorOccurred);
    const long served = sim_->state().commandsServed;
    panel.panSpin()->setFocus();
    panel.panSpin()->selectAll();
    QTest::keyClicks(panel.panSpin(), "200");
    EXPECT_EQ(panel.panSpin()->cleanText(), "200");  // what was typed, not 20
    QTest::keyClick(panel.panSpin(), Qt::Key_Return);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, kWaitMs);
    const std::string message = panel.errorLabel()->text().toStdString();
    EXPECT_THAT(message, ::testing::HasSubstr("Pan 200.00°"));
    EXPECT_THAT(message, ::testing::HasSubstr("outside the PTU's range"));
    EXPECT_THAT(message, ::testing::HasSubstr("nothing was sent"));
    QTest::qWait(300);
    EXPECT_EQ(sim_->state().panTarget, 0);
    EXPECT_EQ(controller.panTargetDeg(), 0.0);
    EXPECT_FALSE(panel.commandLog()->toPlainText().contains("-- move to"));
    EXPECT_GT(sim_->state().commandsServed, served);  // polls went on, but no move
    // The box shows the controller's target again once the refusal is out.
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(panel.panSpin()->value()) < 0.006, kWaitMs);
    // The controller refuses on its own too (NaN as well), before anything is queued.
    controller.moveTo(std::nullopt, -200.0);
    controller.moveTo(std::numeric_limits<double>::quiet_NaN(), std::nullopt);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 3, kWaitMs);
    EXPECT_THAT(errors.at(1).at(0).toString().toStdString(), ::testing::HasSubstr("Tilt -200.00°"));
    EXPECT_EQ(sim_->state().tiltTarget, 0);
    // In range still moves.
    QTest::keyClicks(panel.panSpin(), "");
    panel.panSpin()->selectAll();
    QTest::keyClicks(panel.panSpin(), "20");
    QTest::keyClick(panel.panSpin(), Qt::Key_Return);
    QTRY_VERIFY_WITH_TIMEOUT(sim_->state().panTarget == degToPositions(20.0), kWaitMs);
}

// Issue 22: after HALT, Target shows where the PTU stops, not the old goal, even with the
// keyboard focus still in the box the goal was typed in.
TEST_F(PtuGui, AfterHaltTheTargetIsWhereThePtuStops) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    PtuPanel panel(&controller);
    panel.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&panel));
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    controller.sendCommand("PS100");  // slow: the halt comes mid-way
    QTRY_VERIFY_WITH_TIMEOUT(panel.commandLog()->toPlainText().contains("> PS100"), kWaitMs);
    QTRY_VERIFY_WITH_TIMEOUT(!controller.busy(), kWaitMs);
    panel.panSpin()->setFocus();
    panel.panSpin()->selectAll();
    QTest::keyClicks(panel.panSpin(), "100");
    QTest::keyClick(panel.panSpin(), Qt::Key_Return);
    QTRY_VERIFY_WITH_TIMEOUT(controller.panMoving(), kWaitMs);
    QTest::keyClick(panel.panSpin(), Qt::Key_Escape);  // halt, the focus still in the box
    QTRY_VERIFY_WITH_TIMEOUT(!controller.moving() && controller.panTargetDeg() < 99.0, kWaitMs);
    ASSERT_GT(controller.panDeg(), 0.5);
    EXPECT_NEAR(controller.panTargetDeg(), controller.panDeg(), 0.02);
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(panel.panSpin()->value() - controller.panTargetDeg()) < 0.006,
                             kWaitMs);
    EXPECT_NE(panel.panSpin()->value(), 100.0);
    EXPECT_EQ(panel.panDial()->value(), static_cast<int>(std::lround(controller.panTargetDeg())));
}

TEST_F(PtuGui, PanelOffersTheLastPort) {
    settings_.setValue("ptu/lastPort", "/dev/ttyUSB7");
    PtuController controller(nullptr, &settings_);
    PtuPanel panel(&controller);
    EXPECT_EQ(panel.portBox()->currentText(), "/dev/ttyUSB7");
}

// Issue 11: Halt is the red button of the window, and Esc halts from any widget of it.
TEST_F(PtuGui, EscHaltsFromAFocusedSpinBoxAndHaltIsTheRedButton) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    PtuPanel panel(&controller);
    panel.show();
    EXPECT_GE(panel.haltButton()->minimumHeight(), 40);
    EXPECT_THAT(panel.haltButton()->styleSheet().toStdString(), ::testing::HasSubstr("#c62828"));
    EXPECT_THAT(panel.haltButton()->text().toStdString(), ::testing::HasSubstr("Esc"));
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    const long served = sim_->state().commandsServed;
    panel.tiltSpin()->setFocus();
    QTest::keyClick(panel.tiltSpin(), Qt::Key_Escape);
    QTRY_VERIFY_WITH_TIMEOUT(panel.commandLog()->toPlainText().contains("> H  (halt)"), kWaitMs);
    QTRY_VERIFY_WITH_TIMEOUT(sim_->state().commandsServed > served, kWaitMs);
    EXPECT_TRUE(panel.errorLabel()->text().isEmpty()) << panel.errorLabel()->text().toStdString();
}

TEST_F(PtuGui, TheLostLinkNamesThePortOnceAndTheLampTurnsRed) {
    PtuController controller(nullptr, &settings_);
    controller.setPollInterval(50);
    PtuPanel panel(&controller);
    panel.show();
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    EXPECT_EQ(panel.lamp()->state(), app_widgets::ConnectionLamp::State::Live);
    sim_.reset();  // unplugged
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Lost, kWaitMs);
    const QString message = panel.errorLabel()->text();
    EXPECT_EQ(message.count(link()), 1) << message.toStdString();
    EXPECT_THAT(message.toStdString(), ::testing::HasSubstr("retrying every second"));
    EXPECT_EQ(panel.lamp()->state(), app_widgets::ConnectionLamp::State::Alarm);
}

TEST_F(PtuGui, AnErrorLineMovesNothing) {
    PtuController controller(nullptr, &settings_);
    PtuPanel panel(&controller);
    panel.resize(940, 600);
    panel.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&panel));
    const QPoint halt = panel.haltButton()->mapTo(&panel, QPoint());
    const QPoint pan = panel.panSpin()->mapTo(&panel, QPoint());
    controller.moveTo(1.0, 1.0);  // not connected: an error line
    QTRY_VERIFY_WITH_TIMEOUT(!panel.errorLabel()->text().isEmpty(), kWaitMs);
    QTest::qWait(20);
    EXPECT_EQ(panel.haltButton()->mapTo(&panel, QPoint()), halt);
    EXPECT_EQ(panel.panSpin()->mapTo(&panel, QPoint()), pan);
}

TEST_F(PtuGui, AStalePositionIsGreyedWithItsAge) {
    ManualClock clock;
    PtuController controller(nullptr, &settings_, {}, &clock);
    PtuPanel panel(&controller);
    controller.connectTo(link());
    QTRY_VERIFY_WITH_TIMEOUT(controller.state() == State::Connected, kWaitMs);
    QTRY_VERIFY_WITH_TIMEOUT(panel.panReadback()->text() == "0.00°", kWaitMs);
    EXPECT_EQ(controller.positionFreshness().limit(), std::chrono::milliseconds(550));
    clock.advance(std::chrono::milliseconds(500));
    controller.checkFreshness();  // no event in between: no newer read-back
    EXPECT_FALSE(controller.positionStaleAge());
    clock.advance(std::chrono::milliseconds(500));
    controller.checkFreshness();
    ASSERT_TRUE(controller.positionStaleAge());
    EXPECT_TRUE(panel.panReadback()->property("stale").toBool());
    EXPECT_EQ(panel.panReadback()->text(), "0.00°");
    EXPECT_EQ(panel.panNote()->text(), "1.0 s old");
    // The next poll (250 ms of real time) makes it live again.
    QTRY_VERIFY_WITH_TIMEOUT(!panel.panReadback()->property("stale").toBool(), kWaitMs);
    EXPECT_EQ(panel.panNote()->text(), "");
}

}  // namespace
}  // namespace rosa::ptu
