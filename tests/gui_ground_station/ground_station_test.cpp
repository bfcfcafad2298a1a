// The Ground Station, offscreen, against the real rover daemon (`rosad --sim`, a child
// process) through an in-process hub: the controller alone, then the window.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QImage>
#include <QLabel>
#include <QProcess>
#include <QPushButton>
#include <QTest>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include <sys/stat.h>

#include "main_window.h"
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
        daemon = new QProcess;
        daemon->setProcessChannelMode(QProcess::ForwardedErrorChannel);
        // ROSA_BINARY_DIR from ctest when it arrives; the build tree this test was built in
        // otherwise (ctest's ENVIRONMENT list does not always reach discovered tests).
        const std::filesystem::path build = std::getenv("ROSA_BINARY_DIR")
                                                ? rosa::testing::binaryDir()
                                                : std::filesystem::path(ROSA_GS_TEST_BUILD_DIR);
        const auto rosad = build / "apps/rosad/rosad";
        daemon->start(QString::fromStdString(rosad.string()),
                      {"--hub", QString("127.0.0.1:%1").arg(server->port()), "--secret-file",
                       QString::fromStdString(secretPath), "--sim", "--config",
                       QString::fromStdString(config.string())});
        ASSERT_TRUE(daemon->waitForStarted(5000)) << rosad;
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

    ConnectionSettings settings(const QString& name) const {
        ConnectionSettings s;
        s.host = "127.0.0.1";
        s.port = server->port();
        s.name = name;
        s.secretFile = QString::fromStdString(secretPath);
        return s;
    }

    // Connects and links; the daemon may still be starting, so retry the link request.
    void connectAndLink(Controller& c, const QString& name) {
        ASSERT_TRUE(c.connectToHub(settings(name))) << c.lastError().toStdString();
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
    EXPECT_GE(c.track().size(), 3);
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
    EXPECT_EQ(w.findChild<QLabel*>("stateLabel")->text(), "moving (straight)");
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
    hub::ClientOptions o;
    o.hub = {"127.0.0.1", server->port()};
    o.secret = kSecret;
    o.moduleName = "observer";
    hub::Client observer(o);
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

}  // namespace
