// The Ground Station, offscreen, against the real rover daemon (`rosad --sim`, a child
// process) through an in-process hub: the controller alone, then the window.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QImage>
#include <QLabel>
#include <QPlainTextEdit>
#include <QProcess>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTest>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include <sys/stat.h>
#include <unistd.h>

#include "main_window.h"
#include "options.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"
#include "rosa/testing/paths.h"

using namespace rosa;
using namespace rosa::ground_station;

namespace {

const std::string kSecret = "ground-station-test-secret-42";

class GroundStationTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        QStandardPaths::setTestModeEnabled(true);
        dir = new rosa::testing::TempDir("rosa-gs");
        secretPath = (dir->path() / "secret").string();
        std::ofstream(secretPath) << kSecret;
        ::chmod(secretPath.c_str(), 0600);
        hub::ServerOptions o;
        o.secret = kSecret;
        server = new hub::Server(o);
        server->start();
        // The real daemon on simulated tracks, with a short watchdog for the test.
        const auto config = dir->path() / "rosad.json";
        std::ofstream(config) << R"({"modules": {"marker": {"enabled": false},
            "mobility": {"watchdog_timeout_ms": 600, "tether_reach_mm": 5000}}})";
        daemon = startRosad("rosad");
    }

    // The real daemon as a child process, named `name` on the hub.
    static QProcess* startRosad(const QString& name) {
        auto* process = new QProcess;
        process->setProcessChannelMode(QProcess::ForwardedErrorChannel);
        // ROSA_BINARY_DIR from ctest when it arrives; the build tree this test was built in
        // otherwise (ctest's ENVIRONMENT list does not always reach discovered tests).
        const std::filesystem::path build = std::getenv("ROSA_BINARY_DIR")
                                                ? rosa::testing::binaryDir()
                                                : std::filesystem::path(ROSA_GS_TEST_BUILD_DIR);
        const auto rosad = build / "apps/rosad/rosad";
        const auto config = dir->path() / "rosad.json";
        process->start(QString::fromStdString(rosad.string()),
                       {"--hub", QString("127.0.0.1:%1").arg(server->port()), "--secret-file",
                        QString::fromStdString(secretPath), "--sim", "--config",
                        QString::fromStdString(config.string()), "--name", name});
        EXPECT_TRUE(process->waitForStarted(5000)) << rosad;
        return process;
    }

    static void TearDownTestSuite() {
        daemon->terminate();
        if (!daemon->waitForFinished(5000))
            daemon->kill();
        delete daemon;
        server->stop();
        delete server;
        delete dir;
    }

    ConnectionSettings settings(const QString& name, const QString& rover = "rosad") const {
        ConnectionSettings s;
        s.host = "127.0.0.1";
        s.port = server->port();
        s.name = name;
        s.secretFile = QString::fromStdString(secretPath);
        s.rover = rover;
        return s;
    }

    // A hub client of the test's own (a tracker, an observer) under `name`.
    static hub::ClientOptions clientOptions(const std::string& name) {
        hub::ClientOptions o;
        o.hub = {"127.0.0.1", server->port()};
        o.secret = kSecret;
        o.moduleName = name;
        return o;
    }

    // Connects and links; the daemon may still be starting, so retry the link request.
    void connectAndLink(Controller& c, const QString& name, const QString& rover = "rosad") {
        ASSERT_TRUE(c.connectToHub(settings(name, rover))) << c.lastError().toStdString();
        for (int i = 0; i < 20 && !c.roverLinked(); ++i) {
            c.linkRover();
            (void)QTest::qWaitFor([&] { return c.roverLinked(); }, 500);
        }
        ASSERT_TRUE(c.roverLinked());
    }

    static inline rosa::testing::TempDir* dir = nullptr;
    static inline std::string secretPath;
    static inline hub::Server* server = nullptr;
    static inline QProcess* daemon = nullptr;
};

struct Replies {
    explicit Replies(Controller& c) {
        QObject::connect(
            &c, &Controller::replyReceived,
            [this](const QString& kind, const QString& command, const QString& reason) {
                seen.push_back({kind, command, reason});
            });
    }
    bool has(const QString& kind, const QString& command) const {
        for (const auto& r : seen)
            if (r[0] == kind && r[1] == command)
                return true;
        return false;
    }
    QString reason(const QString& kind) const {
        for (const auto& r : seen)
            if (r[0] == kind)
                return r[2];
        return {};
    }
    std::vector<std::array<QString, 3>> seen;
};

// The map's magenta pixels: the stereo fixes' marks and their legend entry.
int magentaPixels(QWidget* map) {
    const QImage image = map->grab().toImage();
    int n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const QColor px = image.pixelColor(x, y);
            if (px.red() > 180 && px.blue() > 180 && px.green() < 120)
                ++n;
        }
    return n;
}

TEST_F(GroundStationTest, ControllerDrivesTheRoverAndFollowsItsStatus) {
    Controller c;
    Replies replies(c);
    connectAndLink(c, "gs-controller");
    EXPECT_EQ(c.geofence().reach_mm, 5000.0);
    ASSERT_TRUE(c.start());
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("accepted", "start"); }, 3000));
    const double y0 = c.status() ? c.status()->pose.y_mm : 0;
    mobility::DriveCommand d;
    d.mode = mobility::DriveMode::StraightDistance;
    d.speed_mm_s = 200;
    d.distance_mm = 300;
    ASSERT_TRUE(c.drive(d));
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("done", "drive"); }, 8000))
        << replies.reason("stopped").toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.status() && c.status()->state == "idle"; }, 3000));
    const double dy = c.status()->pose.y_mm - y0;
    const double dx = c.status()->pose.x_mm;
    EXPECT_NEAR(std::hypot(dx, dy), 300, 5);  // whichever way it faced
    EXPECT_GE(c.trackPointCount(), 3);
    // Refusals come back with their reason.
    d.mode = mobility::DriveMode::StraightDistance;
    d.distance_mm = 8000;  // beyond the 5 m tether reach of this daemon
    ASSERT_TRUE(c.drive(d));
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("refused", "drive"); }, 3000));
    EXPECT_TRUE(c.lastReason().contains("tether reach of 5000 mm")) << c.lastReason().toStdString();
}

TEST_F(GroundStationTest, WindowGoStopShortcutAndDialogs) {
    Controller c;
    Replies replies(c);
    MainWindow w(c);
    w.resize(1180, 820);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    auto* go = w.findChild<QPushButton*>("goButton");
    auto* startButton = w.findChild<QPushButton*>("startButton");
    ASSERT_TRUE(go && startButton);
    EXPECT_FALSE(go->isEnabled());  // not linked yet
    connectAndLink(c, "gs-window");
    ASSERT_TRUE(QTest::qWaitFor([&] { return go->isEnabled(); }, 2000));
    QTest::mouseClick(startButton, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("accepted", "start"); }, 3000));

    // Mode 2 from the inputs, then Esc while the parameter dialog has the focus.
    w.findChild<QComboBox*>("modeCombo")->setCurrentIndex(1);
    w.findChild<QDoubleSpinBox*>("straightSpeed")->setValue(250);
    QTest::mouseClick(go, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.status() && c.status()->state == "moving"; }, 3000));
    // The operator's name for the mode, never the JSON one.
    EXPECT_EQ(w.findChild<QLabel*>("stateLabel")->text(), "moving (drive straight)");
    const auto from = c.status()->pose;
    ASSERT_TRUE(QTest::qWaitFor(
        [&] {
            return std::hypot(c.status()->pose.x_mm - from.x_mm,
                              c.status()->pose.y_mm - from.y_mm) > 500;
        },
        5000));
    QTest::mouseClick(w.findChild<QPushButton*>("parametersButton"), Qt::LeftButton);
    ParameterDialog* dialog = w.parameterDialog();
    ASSERT_TRUE(QTest::qWaitFor([&] { return dialog->isVisible(); }, 2000));
    auto* slip = dialog->findChild<QDoubleSpinBox*>("slipLeft");
    slip->setFocus();
    QTest::keyClick(slip, Qt::Key_Escape);
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("stopped", "drive"); }, 3000));
    EXPECT_TRUE(replies.reason("stopped").contains("stopped by gs-window"))
        << replies.reason("stopped").toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.status() && c.status()->state == "idle"; }, 3000));

    // Parameter dialog: a wrong value keeps it open with the reason; Restore; OK sends.
    if (!dialog->isVisible())
        QTest::mouseClick(w.findChild<QPushButton*>("parametersButton"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return dialog->isVisible(); }, 2000));
    dialog->findChild<QDoubleSpinBox*>("cmLeft")->setValue(200);
    QTest::mouseClick(dialog->findChild<QPushButton*>("okButton"), Qt::LeftButton);
    EXPECT_TRUE(dialog->isVisible());
    EXPECT_TRUE(
        dialog->findChild<QLabel*>("errorLabel")->text().contains("must equal the track baseline"));
    QTest::mouseClick(dialog->findChild<QPushButton*>("restoreButton"), Qt::LeftButton);
    EXPECT_EQ(dialog->findChild<QDoubleSpinBox*>("cmLeft")->value(), 175.0);
    dialog->findChild<QDoubleSpinBox*>("minRadius")->setValue(250);
    QTest::mouseClick(dialog->findChild<QPushButton*>("okButton"), Qt::LeftButton);
    EXPECT_FALSE(dialog->isVisible());
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.parameters().minimum_turn_radius_mm == 250.0; }, 3000));

    // Cancel changes nothing on the rover.
    QTest::mouseClick(w.findChild<QPushButton*>("parametersButton"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return dialog->isVisible(); }, 2000));
    dialog->findChild<QDoubleSpinBox*>("minRadius")->setValue(900);
    QTest::mouseClick(dialog->findChild<QPushButton*>("cancelButton"), Qt::LeftButton);
    c.linkRover();
    QTest::qWait(200);
    EXPECT_EQ(c.parameters().minimum_turn_radius_mm, 250.0);

    // Mode 7 with a radius whose circle holds the target: refused, the reason shown.
    w.findChild<QComboBox*>("modeCombo")->setCurrentIndex(6);
    w.findChild<QCheckBox*>("faceMinRadius")->setChecked(false);
    w.findChild<QDoubleSpinBox*>("faceRadius")->setValue(2000);
    const auto& s = *c.status();
    // 500 mm to the rover's right: inside the right-hand circle of radius 2000.
    w.findChild<QDoubleSpinBox*>("faceX")->setValue(s.pose.x_mm +
                                                    500 * std::sin(s.pose.heading_rad));
    w.findChild<QDoubleSpinBox*>("faceY")->setValue(s.pose.y_mm -
                                                    500 * std::cos(s.pose.heading_rad));
    QTest::mouseClick(go, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("refused", "drive"); }, 3000));
    EXPECT_TRUE(w.findChild<QLabel*>("reasonLabel")->text().contains("inside its circle"))
        << w.findChild<QLabel*>("reasonLabel")->text().toStdString();

    // The map shows the track (blue) and the rover (orange).
    const QImage image = w.map()->grab().toImage();
    int blue = 0, orange = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const QColor px = image.pixelColor(x, y);
            if (px.blue() > 150 && px.red() < 120 && px.green() < 140)
                ++blue;
            if (px.red() > 200 && px.green() > 130 && px.green() < 190 && px.blue() < 80)
                ++orange;
        }
    EXPECT_GT(blue, 20);
    EXPECT_GT(orange, 20);
}

TEST_F(GroundStationTest, ClosingTheGroundStationStopsTheRoverByWatchdog) {
    Controller driver, watcher;
    Replies replies(watcher);
    connectAndLink(driver, "gs-driver");
    connectAndLink(watcher, "gs-watcher");
    ASSERT_TRUE(driver.start());
    mobility::DriveCommand d;
    d.mode = mobility::DriveMode::Straight;
    d.speed_mm_s = -60;
    ASSERT_TRUE(driver.drive(d));
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return watcher.status() && watcher.status()->state == "moving"; }, 3000));
    // Both ground stations go away: their keep-alives stop, and the daemon's watchdog
    // (600 ms here) stops the tracks. A plain observer, which sends no keep-alives, sees it.
    hub::Client observer(clientOptions("observer"));
    observer.connect();
    ASSERT_TRUE(observer.subscribe({msg::MobilityStatus, std::nullopt, "rosad"}));
    driver.disconnectFromHub();
    watcher.disconnectFromHub();
    std::optional<mobility::protocol::Status> last;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline && !(last && last->state == "idle")) {
        if (auto m = observer.receive({msg::MobilityStatus, std::nullopt, ""},
                                      std::chrono::milliseconds(200)))
            last = mobility::protocol::statusFromJson(nlohmann::json::parse(m->payloadText()));
    }
    ASSERT_TRUE(last);
    EXPECT_EQ(last->state, "idle");
    EXPECT_TRUE(QString::fromStdString(last->last_stop_reason).contains("watchdog"))
        << last->last_stop_reason;
}

// Issue 11: rosad killed mid-drive. Within a second or two the controller says the rover
// is not responding, the window greys the values and refuses Go; when rosad is back the
// track does not join the old position to the new one.
TEST_F(GroundStationTest, RosadKilledMidDriveShowsNotRespondingAndCutsTheTrack) {
    QProcess* victim = startRosad("rosad-victim");
    Controller c;
    MainWindow w(c);
    w.resize(1180, 720);  // the window's size as it opens
    w.show();
    connectAndLink(c, "gs-victim-watch", "rosad-victim");
    ASSERT_TRUE(c.start());
    mobility::DriveCommand d;
    d.mode = mobility::DriveMode::Turn;
    d.radius_mm = 500;
    d.omega_deg_s = -20;
    ASSERT_TRUE(c.drive(d));
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.status() && c.status()->state == "moving"; }, 3000));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.linkState() == Controller::LinkState::Linked; }, 2000));
    const QPointF start(c.status()->pose.x_mm, c.status()->pose.y_mm);
    ASSERT_TRUE(QTest::qWaitFor(
        [&] {
            return std::hypot(c.status()->pose.x_mm - start.x(),
                              c.status()->pose.y_mm - start.y()) > 200;
        },
        5000));  // far enough from where a restarted rosad starts
    auto* go = w.findChild<QPushButton*>("goButton");
    EXPECT_TRUE(go->isEnabled());
    EXPECT_EQ(w.lamp()->state(), app_widgets::ConnectionLamp::State::Live);
    const int segmentsBefore = c.track().size();
    const QSize mapBefore = w.map()->size();

    victim->kill();
    victim->waitForFinished(3000);
    QElapsedTimer since;
    since.start();
    // What the operator sees, not only the controller: the lamp turns red.
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return w.lamp()->state() == app_widgets::ConnectionLamp::State::Alarm; }, 2000));
    EXPECT_LT(since.elapsed(), 2000);
    EXPECT_EQ(c.linkState(), Controller::LinkState::RoverSilent);
    EXPECT_TRUE(c.linkText().contains("rosad-victim not responding")) << c.linkText().toStdString();
    EXPECT_FALSE(go->isEnabled());
    EXPECT_TRUE(w.windowTitle().contains("NOT RESPONDING")) << w.windowTitle().toStdString();
    auto* state = w.findChild<QLabel*>("stateLabel");
    EXPECT_TRUE(state->text().startsWith("NOT RESPONDING")) << state->text().toStdString();
    auto* left = w.findChild<QLabel*>("leftLabel");
    EXPECT_TRUE(left->property("stale").toBool());
    EXPECT_TRUE(left->text().contains("old")) << left->text().toStdString();

    // rosad back (a fresh start, at the lander again): live again, in a new track segment.
    delete victim;
    victim = startRosad("rosad-victim");
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.linkState() == Controller::LinkState::Linked; }, 8000));
    EXPECT_GT(c.track().size(), segmentsBefore);
    EXPECT_FALSE(left->property("stale").toBool());
    // Issue 22: the jump back to the start pose is told, in the log and as the last message.
    auto* log = w.findChild<QPlainTextEdit*>("log");
    EXPECT_TRUE(log->toPlainText().contains("rosad-victim back"))
        << log->toPlainText().toStdString();
    EXPECT_TRUE(c.message().contains("its position jumped")) << c.message().toStdString();
    EXPECT_FALSE(c.messageAge());  // current
    auto* reason = w.findChild<QLabel*>("reasonLabel");
    EXPECT_TRUE(reason->text().contains("jumped")) << reason->text().toStdString();
    EXPECT_FALSE(reason->property("stale").toBool());
    QTest::qWait(50);
    EXPECT_EQ(w.map()->size(), mapBefore) << "a long message shrank the map";
    EXPECT_LE(reason->heightForWidth(reason->width()), reason->height()) << "the message is cut";
    EXPECT_TRUE(QTest::qWaitFor([&] { return go->isEnabled(); }, 2000));
    victim->terminate();
    victim->waitForFinished(5000);
    delete victim;
}

// The same staleness on an injected clock: exactly when the status turns stale.
TEST_F(GroundStationTest, StatusFreshnessFollowsTheInjectedClock) {
    ManualClock clock;
    Controller c(nullptr, &clock);
    connectAndLink(c, "gs-manual-clock");
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.status().has_value(); }, 3000));
    c.checkFreshness();
    EXPECT_EQ(c.linkState(), Controller::LinkState::Linked);
    EXPECT_EQ(c.statusFreshness().limit(), std::chrono::milliseconds(400));
    clock.advance(std::chrono::milliseconds(390));
    c.checkFreshness();  // no event processed in between: no newer status can arrive
    EXPECT_EQ(c.linkState(), Controller::LinkState::Linked);
    EXPECT_FALSE(c.staleStatusAge());
    clock.advance(std::chrono::milliseconds(20));
    c.checkFreshness();
    EXPECT_EQ(c.linkState(), Controller::LinkState::RoverSilent);
    ASSERT_TRUE(c.staleStatusAge());
    EXPECT_EQ(*c.staleStatusAge(), std::chrono::milliseconds(410));
    const int segments = c.track().size();
    // The next status (rosad is alive) makes it live again, in a segment of its own.
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.linkState() == Controller::LinkState::Linked; }, 2000));
    EXPECT_EQ(c.track().size(), segments + 1);
}

// Keep-alives and reply time-outs run on the injected clock too (rosa::mobility_client):
// against a "rover" that takes commands and never answers.
TEST_F(GroundStationTest, KeepAlivesAndAnUnansweredCommandFollowTheInjectedClock) {
    hub::Client mute(clientOptions("gs-mute-rover"));
    mute.connect();
    ManualClock clock;
    Controller c(nullptr, &clock);
    Replies replies(c);
    ASSERT_TRUE(c.connectToHub(settings("gs-mute-clock", "gs-mute-rover")))
        << c.lastError().toStdString();
    auto keepAlives = [&] {
        int n = 0;
        while (mute.receive({msg::KeepAlive, std::nullopt, "gs-mute-clock"},
                            std::chrono::milliseconds(n == 0 ? 500 : 50)))
            ++n;
        return n;
    };
    c.pollRover();
    EXPECT_EQ(keepAlives(), 1);  // the first at once
    clock.advance(std::chrono::milliseconds(150));
    c.pollRover();
    EXPECT_FALSE(mute.receive({msg::KeepAlive, std::nullopt, ""}, std::chrono::milliseconds(100)));
    clock.advance(std::chrono::milliseconds(50));
    c.pollRover();
    EXPECT_EQ(keepAlives(), 1);  // 200 ms after the first

    ASSERT_TRUE(c.start());
    ASSERT_TRUE(mute.receive({msg::MobilityCommand, std::nullopt, "gs-mute-clock"},
                             std::chrono::seconds(2)));
    clock.advance(std::chrono::milliseconds(2990));
    c.pollRover();
    EXPECT_FALSE(replies.has("no answer", "start"));
    clock.advance(std::chrono::milliseconds(10));
    c.pollRover();
    EXPECT_TRUE(replies.has("no answer", "start"));
    EXPECT_TRUE(
        c.lastReason().contains("no answer from the rover daemon 'gs-mute-rover' within "
                                "3000 ms"))
        << c.lastReason().toStdString();
    c.disconnectFromHub();
    mute.close();
}

TEST_F(GroundStationTest, ARefusedNameShowsTheReasonInTheWindow) {
    Controller first, second;
    ASSERT_TRUE(first.connectToHub(settings("gs-same-name")));
    MainWindow w(second);
    EXPECT_FALSE(second.connectToHub(settings("gs-same-name")));
    const QString text = w.findChild<QLabel*>("connectionLabel")->text();
    EXPECT_TRUE(text.startsWith("not connected: ")) << text.toStdString();
    EXPECT_GT(text.size(), QString("not connected: ").size() + 5) << text.toStdString();
    EXPECT_EQ(w.lamp()->state(), app_widgets::ConnectionLamp::State::Alarm);
}

TEST_F(GroundStationTest, ADriveFromAnotherProgramIsLogged) {
    Controller driver, watcher;
    QStringList log;
    QObject::connect(&watcher, &Controller::logMessage, [&](const QString& l) { log << l; });
    connectAndLink(driver, "gs-other-driver");
    connectAndLink(watcher, "gs-other-watcher");
    ASSERT_TRUE(driver.start());
    mobility::DriveCommand d;
    d.mode = mobility::DriveMode::StraightDistance;
    d.speed_mm_s = 200;
    d.distance_mm = 50;
    ASSERT_TRUE(driver.drive(d));
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return log.join("\n").contains("gs-other-driver's drive: accepted"); }, 3000))
        << log.join("\n").toStdString();
}

TEST_F(GroundStationTest, StereoFixesAreKeptAndDrawnApartFromTheTrack) {
    Controller c;
    MainWindow w(c);
    w.resize(1180, 720);
    w.show();
    connectAndLink(c, "gs-fixes");
    hub::Client tracker(clientOptions("led-tracker-test"));
    tracker.connect();
    const std::string fix =
        R"({"frame":"site","x_mm":400,"y_mm":-300,"z_mm":45,"time_ms":1234,"residual_px":0.4})";
    ASSERT_TRUE(
        tracker.publish(msg::Localization, 1, hub::Message::bytes(fix), hub::Delivery::Reliable));
    // A fix that is not finite is refused, not drawn.
    tracker.publish(msg::Localization, 1,
                    hub::Message::bytes(R"({"frame":"site","x_mm":-1e308,"y_mm":0,"z_mm":0,)"
                                        R"("time_ms":1,"residual_px":0})"),
                    hub::Delivery::Reliable);
    ASSERT_TRUE(QTest::qWaitFor([&] { return !c.fixes().isEmpty(); }, 3000));
    QTest::qWait(200);
    ASSERT_EQ(c.fixes().size(), 1);
    EXPECT_EQ(c.fixes()[0].at, QPointF(400, -300));
    EXPECT_FALSE(c.fixes()[0].heading_deg);
    EXPECT_EQ(c.fixes()[0].sender, "led-tracker-test");
    EXPECT_THROW(stereoFixFromJson(nlohmann::json::parse(R"({"frame":"camera","x_mm":1})")),
                 std::invalid_argument);
    // Magenta marks (the fix, and its legend entry) beside the blue track.
    EXPECT_GT(magentaPixels(w.map()), 40);
}

// Issue 22: "Last message" is what holds now: a refusal is current until a newer command
// is accepted, then greyed with its age.
TEST_F(GroundStationTest, TheLastMessageIsMarkedOldWhenANewerCommandIsAccepted) {
    Controller c;
    Replies replies(c);
    MainWindow w(c);
    w.show();
    connectAndLink(c, "gs-last-message");
    ASSERT_TRUE(c.start());
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("accepted", "start"); }, 3000));
    mobility::DriveCommand d;
    d.mode = mobility::DriveMode::StraightDistance;
    d.speed_mm_s = 100;
    d.distance_mm = 8000;  // beyond the 5 m tether reach: refused
    ASSERT_TRUE(c.drive(d));
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("refused", "drive"); }, 3000));
    auto* reason = w.findChild<QLabel*>("reasonLabel");
    EXPECT_TRUE(c.message().contains("tether reach")) << c.message().toStdString();
    EXPECT_FALSE(c.messageAge());
    EXPECT_TRUE(reason->text().contains("tether reach")) << reason->text().toStdString();
    EXPECT_FALSE(reason->property("stale").toBool());
    // A drive the rover takes: the refusal is history now.
    d.distance_mm = 50;
    ASSERT_TRUE(c.drive(d));
    ASSERT_TRUE(QTest::qWaitFor([&] { return replies.has("accepted", "drive"); }, 3000));
    ASSERT_TRUE(c.messageAge());
    EXPECT_TRUE(c.message().contains("tether reach"));  // kept, as history
    EXPECT_TRUE(reason->property("stale").toBool()) << reason->text().toStdString();
    EXPECT_TRUE(reason->text().contains("old)")) << reason->text().toStdString();
    c.stop();
}

// Issue 22: the status line appearing never shrinks the map.
TEST_F(GroundStationTest, TheMapKeepsItsSizeWhenTheStatusLineAppears) {
    Controller c;
    MainWindow w(c);
    w.resize(1180, 720);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    QTest::qWait(50);
    const QSize before = w.map()->size();
    w.go();  // not connected: the reason goes to the status line
    QTest::qWait(50);
    EXPECT_FALSE(w.statusBar()->currentMessage().isEmpty());
    EXPECT_EQ(w.map()->size(), before);
}

// Issue 22: a fix where the rover stands is drawn over it, never hidden by it.
TEST_F(GroundStationTest, AStereoFixUnderAStillRoverStaysInView) {
    Controller c;
    MainWindow w(c);
    w.resize(1180, 720);
    w.show();
    connectAndLink(c, "gs-fix-under-rover");
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.status().has_value(); }, 3000));
    const int legendOnly = magentaPixels(w.map());
    hub::Client tracker(clientOptions("led-tracker-under-rover"));
    tracker.connect();
    const nlohmann::json fix = {{"frame", "site"},
                                {"x_mm", c.status()->pose.x_mm},
                                {"y_mm", c.status()->pose.y_mm},
                                {"z_mm", 45},
                                {"time_ms", 1},
                                {"residual_px", 0.3}};
    ASSERT_TRUE(tracker.publish(msg::Localization, 1, hub::Message::bytes(fix.dump()),
                                hub::Delivery::Reliable));
    ASSERT_TRUE(QTest::qWaitFor([&] { return !c.fixes().isEmpty(); }, 3000));
    EXPECT_GT(magentaPixels(w.map()), legendOnly + 30) << "the fix is hidden under the rover";
}

TEST_F(GroundStationTest, TheWindowFitsA1280x800ScreenAndTheLogWraps) {
    Controller c;
    MainWindow w(c);
    const QSize min = w.minimumSizeHint();
    EXPECT_LE(min.height(), 740) << min.height();  // 800 less a title bar and a panel
    EXPECT_LE(min.width(), 1280) << min.width();
    w.resize(1180, 720);
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    EXPECT_LE(w.frameGeometry().height(), 800);
    auto* stop = w.findChild<QPushButton*>("stopButton");
    EXPECT_TRUE(stop->isVisible());
    EXPECT_LE(stop->mapTo(&w, QPoint(0, stop->height())).y(), 720);
    auto* log = w.findChild<QPlainTextEdit*>("log");
    ASSERT_TRUE(log);
    EXPECT_EQ(log->lineWrapMode(), QPlainTextEdit::WidgetWidth);
}

TEST_F(GroundStationTest, NameWithASpaceAndRememberedSettings) {
    QString error;
    ConnectionSettings remembered;
    remembered.host = "10.0.0.7";
    remembered.port = 5601;
    remembered.name = "gs-remembered";
    const auto o =
        parseOptions({"ground_station", "--name", "gs two", "--connect"}, remembered, error);
    ASSERT_TRUE(o) << error.toStdString();
    EXPECT_EQ(o->settings.name, "gs two");
    EXPECT_EQ(o->settings.host, "10.0.0.7");  // not given: the remembered one
    EXPECT_TRUE(o->connect);
    EXPECT_FALSE(parseOptions({"ground_station", "--hub", "nohost"}, remembered, error));
    EXPECT_TRUE(error.contains("HOST:PORT"));

    // A connection that worked is remembered (in the test-mode settings location).
    const QString file =
        QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation) + "/gs-test.ini";
    QFile::remove(file);
    {
        QSettings store(file, QSettings::IniFormat);
        Controller c;
        c.rememberIn(&store);
        ASSERT_TRUE(c.connectToHub(settings("gs-remember-me")));
    }
    QSettings again(file, QSettings::IniFormat);
    const ConnectionSettings back = ConnectionSettings::load(again);
    EXPECT_EQ(back.name, "gs-remember-me");
    EXPECT_EQ(back.port, server->port());
    EXPECT_EQ(back.secretFile, QString::fromStdString(secretPath));
    QFile::remove(file);
}

// Under X11 Qt takes "--name NAME" out of argv for itself (the X instance name): the
// program, run on a real X server (Xvfb), must still join the hub under that name.
TEST_F(GroundStationTest, NameOptionWithASpaceReachesTheHubUnderX11) {
    const QString xvfb = QStandardPaths::findExecutable("Xvfb");
    if (xvfb.isEmpty())
        GTEST_SKIP() << "Xvfb is not installed (scripts/setup.sh installs it)";
    const QString display = QString(":%1").arg(90 + ::getpid() % 400);
    QProcess x;
    x.start(xvfb, {display, "-screen", "0", "1280x800x24", "-nolisten", "tcp"});
    ASSERT_TRUE(x.waitForStarted(5000));
    QProcess gs;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("QT_QPA_PLATFORM", "xcb");
    env.insert("DISPLAY", display);
    env.insert("XDG_CONFIG_HOME", QString::fromStdString((dir->path() / "xdg").string()));
    gs.setProcessEnvironment(env);
    gs.setProcessChannelMode(QProcess::ForwardedChannels);
    const std::filesystem::path build = std::getenv("ROSA_BINARY_DIR")
                                            ? rosa::testing::binaryDir()
                                            : std::filesystem::path(ROSA_GS_TEST_BUILD_DIR);
    hub::Client watcher(clientOptions("name-watcher"));
    watcher.connect();
    bool found = false;
    // The X server may take a moment to accept clients: start again if the program quits.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (!found && std::chrono::steady_clock::now() < deadline) {
        if (gs.state() == QProcess::NotRunning)
            gs.start(
                QString::fromStdString((build / "apps/ground_station/ground_station").string()),
                {"--hub", QString("127.0.0.1:%1").arg(server->port()), "--secret-file",
                 QString::fromStdString(secretPath), "--name", "gs-x11-name", "--connect"});
        QTest::qWait(200);
        for (const auto& m : watcher.listModules())
            found = found || m.name == "gs-x11-name";
    }
    gs.terminate();
    gs.waitForFinished(5000);
    x.terminate();
    x.waitForFinished(5000);
    EXPECT_TRUE(found) << "ground_station did not register as gs-x11-name";
}

}  // namespace
