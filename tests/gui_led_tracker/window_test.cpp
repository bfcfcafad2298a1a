// The LED Tracker's window at the operator's 1280 x 800, offscreen: every control and column
// in view, what it offers without --sim, the calibration it could not find, the export in
// the background, the map following the PTU, the stop labels and the stale camera banner.

#include <gtest/gtest.h>

#include <QComboBox>
#include <QHeaderView>
#include <QLabel>
#include <QProcess>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSignalSpy>
#include <QTabBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <filesystem>
#include <numeric>

#include "main_window.h"
#include "rosa/capture/capture_set.h"
#include "rosa/ptu/simulator.h"
#include "rosa/ptu_control/ptu_controller.h"
#include "rosa/ptu_widgets/ptu_panel.h"
#include "rosa/scene/renderer.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"
#include "views.h"

namespace rosa::led_tracker {
namespace {

namespace fs = std::filesystem;
using led_tracker_control::CameraChoice;

TEST(LedTrackerWindow, AtTheOperatorsSizeEveryControlAndColumnIsInView) {
    LedTrackerController controller;
    MainWindow window(&controller, nullptr);
    window.resize(1280, 800);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    auto* tabs = window.findChild<QTabWidget*>("systemConfiguration");
    ASSERT_NE(tabs, nullptr);
    // Every tab title in view: no scroll arrows hiding Settings.
    EXPECT_LE(tabs->tabBar()->sizeHint().width(), tabs->width());
    // The PTU tab: the panel whole, no horizontal scrolling to reach Connect.
    window.showConfigTab("PTU");
    QTest::qWait(50);
    auto* panel = window.findChild<ptu::PtuPanel*>();
    ASSERT_NE(panel, nullptr);
    auto* scroll = qobject_cast<QScrollArea*>(panel->parentWidget()->parentWidget());
    ASSERT_NE(scroll, nullptr);
    EXPECT_LE(panel->minimumSizeHint().width(), scroll->viewport()->width());
    EXPECT_EQ(scroll->horizontalScrollBar()->maximum(), 0);
    // The fixes table: every column, the last ones too, wide enough for its title and its
    // widest number.
    QTableWidget* table = window.fixesTable();
    const QFontMetrics fm(table->font());
    const QStringList widest{"00:00:00", "16",     "middle", "-9999", "-9999",  "99999",
                             "-99999",   "-99999", "999",    "0.00",  "-179.9", "-89.9"};
    int total = 0;
    for (int c = 0; c < table->columnCount(); ++c) {
        const QString title = table->horizontalHeaderItem(c)->text();
        const int need = std::max(fm.horizontalAdvance(title), fm.horizontalAdvance(widest[c])) + 6;
        EXPECT_GE(table->horizontalHeader()->sectionSize(c), need) << title.toStdString();
        total += table->horizontalHeader()->sectionSize(c);
    }
    EXPECT_LE(total, table->viewport()->width());
}

TEST(LedTrackerWindow, OffersTheSimulatedCameraOnlyWithSim) {
    LedTrackerController controller;
    MainWindow window(&controller, nullptr);
    for (const char* name : {"leftSource", "rightSource"}) {
        auto* box = window.findChild<QComboBox*>(name);
        ASSERT_NE(box, nullptr);
        EXPECT_EQ(box->findData(int(CameraChoice::Kind::Simulated)), -1);
        EXPECT_NE(box->findData(int(CameraChoice::Kind::Replay)), -1);
        EXPECT_NE(box->findData(int(CameraChoice::Kind::Device)), -1);
    }
}

TEST(LedTrackerWindow, WithoutACalibrationItOpensSayingSoWithAWayToChooseOne) {
    LedTrackerController controller;
    MainWindow window(&controller, nullptr);
    window.setCalibrationProblem("No calibration found (looked for /nowhere/thesis-lander.yaml).");
    window.resize(1280, 800);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    QWidget* banner = window.calibrationBanner();
    ASSERT_TRUE(banner->isVisible());
    bool textSaysWhere = false, canChoose = false;
    for (auto* label : banner->findChildren<QLabel*>())
        textSaysWhere |= label->text().contains("looked for /nowhere/thesis-lander.yaml") &&
                         label->text().contains("tracking is refused");
    for (auto* button : banner->findChildren<QPushButton*>())
        canChoose |= button->text().startsWith("Choose calibration");
    EXPECT_TRUE(textSaysWhere);
    EXPECT_TRUE(canChoose);
    // Once one is loaded the banner goes: it said what was true then, not now.
    ASSERT_TRUE(controller.loadCalibrationFile(QString::fromStdString(
        (rosa::testing::sourceDir() / "data" / "calib" / "thesis-lander.yaml").string())));
    window.setCalibrationProblem({});
    EXPECT_FALSE(banner->isVisible());
}

TEST(LedTrackerWindow, StartsOutsideTheRepositoryWithoutCalibrationArgument) {
    QTemporaryDir dir;
    QProcess program;
    program.setWorkingDirectory(dir.path());
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("QT_QPA_PLATFORM", "offscreen");
    env.insert("XDG_CONFIG_HOME", dir.path());  // no calibration remembered
    program.setProcessEnvironment(env);
    const fs::path exe = rosa::testing::binaryDir() / "apps" / "led_tracker" / "led_tracker";
    program.start(QString::fromStdString(exe.string()),
                  {"--screenshot", dir.filePath("shot.png"), "--screenshot-after", "1"});
    ASSERT_TRUE(program.waitForFinished(30000));
    const QString err = QString::fromLocal8Bit(program.readAllStandardError());
    EXPECT_EQ(program.exitCode(), 0) << err.toStdString();
    EXPECT_TRUE(err.contains("screenshot")) << err.toStdString();  // the window ran
    EXPECT_FALSE(err.contains("calibration")) << err.toStdString();
}

TEST(LedTrackerWindow, ExportsInTheBackgroundShowingProgressWithHaltUsable) {
    QTemporaryDir dir;
    LedTrackerController controller;
    MainWindow window(&controller, nullptr);
    window.show();
    QSignalSpy finished(&controller, &LedTrackerController::exportFinished);
    window.exportInto(dir.path());
    EXPECT_TRUE(window.exportProgress()->isVisible());
    EXPECT_FALSE(window.exportButton()->isEnabled());
    EXPECT_TRUE(window.haltButton()->isEnabled());
    ASSERT_TRUE(finished.wait(20000));
    EXPECT_FALSE(window.exportProgress()->isVisible());
    EXPECT_TRUE(window.exportButton()->isEnabled());
    EXPECT_TRUE(fs::exists(fs::path(finished.at(0).at(0).toString().toStdString()) / "fixes.csv"));
}

TEST(LedTrackerWindow, TheMapsFieldOfViewFollowsAPanMadeFromThePanel) {
    QTemporaryDir dir;
    const fs::path link = fs::path(dir.path().toStdString()) / "ptu";
    ptu::Simulator sim(ptu::SimulatorConfig{}, SteadyClock::instance(), link);
    LedTrackerController controller;
    controller.ptu()->connectTo(QString::fromStdString(link.string()));
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return controller.ptu()->state() == ptu::PtuController::State::Connected; }, 10000));
    SiteMap map(&controller);
    map.resize(400, 300);
    map.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&map));
    controller.ptu()->movePan(25);
    EXPECT_TRUE(QTest::qWaitFor([&] { return std::abs(map.drawnPanDeg() - 25) < 0.3; }, 10000))
        << map.drawnPanDeg();
}

TEST(LedTrackerWindow, StopLabelsNeverOverlap) {
    QFont font;
    const QFontMetrics fm(font);
    // Tracked again and again where the rover stands: one label for the six.
    std::vector<std::pair<int, QPointF>> same;
    for (int stop = 1; stop <= 6; ++stop)
        same.emplace_back(stop, QPointF(100 + 0.5 * stop, 80));
    const auto one = layoutStopLabels(same, fm);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].text, "1-6");
    // Sixteen stops 1 m apart on a small map (6 px): none on another.
    std::vector<std::pair<int, QPointF>> line;
    for (int stop = 1; stop <= 16; ++stop)
        line.emplace_back(stop, QPointF(100, 200 - 6.0 * stop));
    const auto labels = layoutStopLabels(line, fm);
    for (std::size_t i = 0; i < labels.size(); ++i)
        for (std::size_t j = i + 1; j < labels.size(); ++j)
            EXPECT_FALSE(labels[i].box.intersects(labels[j].box))
                << labels[i].text.toStdString() << " on " << labels[j].text.toStdString();
    // Every stop is named once ("1-3", "4, 5").
    std::vector<int> named;
    for (const auto& l : labels) {
        for (const QString& part : l.text.split(", ")) {
            const QStringList ends = part.split('-');
            for (int stop = ends.front().toInt(); stop <= ends.back().toInt(); ++stop)
                named.push_back(stop);
        }
    }
    std::sort(named.begin(), named.end());
    std::vector<int> all(16);
    std::iota(all.begin(), all.end(), 1);
    EXPECT_EQ(named, all);
}

TEST(LedTrackerWindow, AStaleCameraShowsTheBannerOverItsLastFrame) {
    QTemporaryDir dir;
    const auto calibration = rosa::testing::thesisCalibration();
    scene::Renderer renderer(calibration);
    scene::RoverPose pose;
    const auto set = renderer.renderCaptureSet(
        scene::aimAt(calibration, scene::ledPositionBase(pose, rosa::Led::Middle)), pose,
        {rosa::Led::Middle}, 0.5, 3);
    const fs::path run = fs::path(dir.path().toStdString()) / "run";
    capture::writeCaptureSet(run, set);
    ManualClock clock(TimePoint{} + std::chrono::hours(1));
    LedTrackerController controller(nullptr, &clock);
    CameraChoice choice;
    choice.kind = CameraChoice::Kind::Replay;
    choice.replayFolder = QString::fromStdString(run.string());
    ASSERT_TRUE(controller.connectCamera(Side::Left, choice));
    CameraView view(&controller, Side::Left);
    view.resize(420, 315);
    view.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return controller.cameraFreshness(Side::Left).known(); }, 5000));
    view.repaint();
    EXPECT_TRUE(view.bannerText().isEmpty()) << view.bannerText().toStdString();
    clock.advance(std::chrono::seconds(3));
    view.repaint();
    EXPECT_TRUE(view.bannerText().startsWith("STALE: no frame for 3.0 s"))
        << view.bannerText().toStdString() << " / "
        << controller.cameraStatus(Side::Left).text.toStdString();
}

}  // namespace
}  // namespace rosa::led_tracker
