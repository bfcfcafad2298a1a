// The LED Tracker's controller driven without its window against the simulated world:
// tracking started and stopped, a camera unplugged mid-run, the PTU taken over by hand,
// the export written (and never over an earlier one) in the background, a recorded run
// replayed, a PTU killed and back, and what the lamps and views say while all that happens.

#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <filesystem>
#include <fstream>

#include "rosa/capture/capture_set.h"
#include "rosa/core/clock.h"
#include "rosa/led_tracker_control/controller.h"
#include "rosa/mission/sim_world.h"
#include "rosa/ptu/simulator.h"
#include "rosa/ptu_control/ptu_controller.h"
#include "rosa/scene/renderer.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

namespace rosa::led_tracker_control {
namespace {

namespace fs = std::filesystem;
using Phase = LedTrackerController::Phase;

struct SimTracker {
    SimTracker() {
        controller.setCalibration(rosa::testing::thesisCalibration());
        controller.startSimulation(mission::routeByName("short"),
                                   fs::path(dir.path().toStdString()) / "secret");
        // The PTU is connected and pointed at the rover, both cameras show frames.
        EXPECT_TRUE(QTest::qWaitFor(
            [&] {
                return controller.ptu()->state() == ptu::PtuController::State::Connected &&
                       !controller.ptu()->moving() && controller.ptu()->tiltDeg() < -10 &&
                       controller.cameraFreshness(Side::Left).fresh() &&
                       controller.cameraFreshness(Side::Right).fresh();
            },
            15000))
            << "PTU " << static_cast<int>(controller.ptu()->state()) << " tilt "
            << controller.ptu()->tiltDeg() << " error "
            << controller.ptu()->lastError().toStdString() << " left fresh "
            << controller.cameraFreshness(Side::Left).fresh() << " right fresh "
            << controller.cameraFreshness(Side::Right).fresh() << " "
            << controller.lastProblem().toStdString();
    }
    bool waitIdle(int ms = 15000) {
        return QTest::qWaitFor([&] { return controller.phase() == Phase::Idle; }, ms);
    }
    bool waitFixes(int stops, int ms = 30000) {
        return QTest::qWaitFor([&] { return controller.stopsTracked() >= stops; }, ms);
    }
    // Tracks until `stops` stops have fixes, then stops tracking and waits until idle.
    ::testing::AssertionResult trackFixesAndStop(int stops) {
        if (!controller.startTracking())
            return ::testing::AssertionFailure()
                   << "tracking did not start: " << controller.lastError().toStdString();
        if (!waitFixes(stops))
            return ::testing::AssertionFailure()
                   << "fewer than " << stops
                   << " stops tracked: " << controller.lastProblem().toStdString();
        controller.stopTracking();
        if (!waitIdle())
            return ::testing::AssertionFailure() << "not idle after the stop";
        return ::testing::AssertionSuccess();
    }
    QTemporaryDir dir;
    LedTrackerController controller;
};

bool stepsContain(const QStringList& steps, const QString& text) {
    for (const QString& s : steps)
        if (s.contains(text))
            return true;
    return false;
}

// A recorded run as `rosa render` makes it: the rover 3 m out, every LED lit in turn; with
// `inView` false the PTU looked 90 degrees away (no LED in either image).
fs::path renderRun(const fs::path& dir, bool inView = true) {
    const auto calibration = rosa::testing::thesisCalibration();
    scene::Renderer renderer(calibration);
    scene::RoverPose pose;
    pose.xMm = -3000;
    frames::PtuAngles angles =
        scene::aimAt(calibration, scene::ledPositionBase(pose, rosa::Led::Middle));
    if (!inView)
        angles.panDeg += 90;
    const auto set = renderer.renderCaptureSet(
        angles, pose, {rosa::Led::Rear, rosa::Led::Middle, rosa::Led::Front},
        renderer.brightnessForPeak(3000, 180), 7);
    capture::writeCaptureSet(dir, set);
    return dir;
}

// A PTU-46 simulator on a pty behind `link`, and the controller's panel connected to it.
std::unique_ptr<ptu::Simulator> startPtu(const fs::path& link) {
    return std::make_unique<ptu::Simulator>(ptu::SimulatorConfig{}, SteadyClock::instance(), link);
}

bool connectPanel(LedTrackerController& c, const fs::path& link) {
    c.ptu()->connectTo(QString::fromStdString(link.string()));
    return QTest::qWaitFor([&] { return c.ptu()->state() == ptu::PtuController::State::Connected; },
                           10000);
}

CameraChoice recorded(const fs::path& dir) {
    CameraChoice choice;
    choice.kind = CameraChoice::Kind::Replay;
    choice.replayFolder = QString::fromStdString(dir.string());
    return choice;
}

TEST(LedTracker, RefusesToTrackWithoutCamerasPtuAndHubSayingWhat) {
    LedTrackerController controller;
    EXPECT_FALSE(controller.startTracking());
    EXPECT_TRUE(controller.lastError().contains("no calibration is loaded"));
    EXPECT_TRUE(controller.lastError().contains("left camera is not connected"));
    EXPECT_TRUE(controller.lastError().contains("PTU is not connected"));
    EXPECT_TRUE(controller.lastError().contains("hub"));
    EXPECT_EQ(controller.phase(), Phase::Idle);
}

TEST(LedTracker, TracksPublishesFixesStopsAndExportsWithoutOverwriting) {
    SimTracker rig;
    auto& c = rig.controller;
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    EXPECT_EQ(c.phase(), Phase::Tracking);
    // While tracking the tracker holds the PTU; the panel's controller let go of it.
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Disconnected; }, 5000));
    ASSERT_TRUE(rig.waitFixes(1)) << c.lastProblem().toStdString();
    EXPECT_TRUE(stepsContain(c.steps(), "background pair"));
    EXPECT_TRUE(stepsContain(c.steps(), "middle LED lit"));
    EXPECT_TRUE(stepsContain(c.steps(), "fix"));
    EXPECT_GE(c.fixesPublished(), 1);
    // The middle LED's fix is where the simulated rover's LED really is.
    const Eigen::Vector3d truth = c.simWorld()->trueLedBase(rosa::Led::Middle);
    bool found = false;
    for (const FixRow& row : c.fixes()) {
        if (row.led == rosa::Led::Middle) {
            EXPECT_LT((row.baseMm - truth).norm(), 20.0);
            EXPECT_TRUE(row.headingDeg.has_value());
            found = true;
        }
    }
    EXPECT_TRUE(found);
    // The overlays' data: the LEDs seen in both views, the epipolar line in the right one.
    EXPECT_GE(c.view(Side::Left).seen.size(), 3u);
    EXPECT_GE(c.view(Side::Right).seen.size(), 3u);
    EXPECT_GE(c.view(Side::Right).epipolar.size(), 10u);

    c.stopTracking();
    ASSERT_TRUE(rig.waitIdle());
    // The PTU is back on the panel.
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Connected; }, 5000));

    const QString folder = c.exportTo(rig.dir.path());
    ASSERT_FALSE(folder.isEmpty()) << c.lastError().toStdString();
    const fs::path out = folder.toStdString();
    std::ifstream csv(out / "fixes.csv");
    std::string header, row;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("time,stop,led,camera_x_mm", 0), 0u);
    ASSERT_TRUE(std::getline(csv, row));
    EXPECT_TRUE(fs::exists(out / "fixes.json"));
    EXPECT_TRUE(fs::exists(out / "stops" / "stop-01" / "capture.json"));
    // A second export goes to a new folder; the same folder again is refused.
    const QString second = c.exportTo(rig.dir.path());
    EXPECT_FALSE(second.isEmpty());
    EXPECT_NE(second, folder);
    EXPECT_FALSE(c.exportInto(folder));
    EXPECT_TRUE(c.lastError().contains("not empty"));
}

TEST(LedTracker, ACameraUnpluggedMidRunIsReportedAndTrackingStopsCleanly) {
    SimTracker rig;
    auto& c = rig.controller;
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return stepsContain(c.steps(), "middle LED lit"); }, 10000));
    c.simWorld()->rightCamera().unplug();
    ASSERT_TRUE(rig.waitIdle());
    EXPECT_TRUE(c.lastProblem().contains("right camera lost")) << c.lastProblem().toStdString();
    EXPECT_FALSE(c.cameraConnected(Side::Right));
    EXPECT_TRUE(c.cameraConnected(Side::Left));
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Connected; }, 5000));
    // Tracking again is refused, naming the camera.
    EXPECT_FALSE(c.startTracking());
    EXPECT_TRUE(c.lastError().contains("right camera"));
}

TEST(LedTracker, ThePtuTakenOverByHandStopsTrackingAndMovesAsCommanded) {
    SimTracker rig;
    auto& c = rig.controller;
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return stepsContain(c.steps(), "middle LED lit"); }, 10000));
    c.takeOverPtu();
    EXPECT_EQ(c.phase(), Phase::Stopping);
    ASSERT_TRUE(rig.waitIdle());
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Connected; }, 5000));
    const double before = c.ptu()->panDeg();
    c.ptu()->movePan(before + 20);
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return std::abs(c.ptu()->panDeg() - (before + 20)) < 0.2 && !c.ptu()->moving(); },
        10000));
}

TEST(LedTracker, DrivesTheSimulatedRoverAlongARouteTrackingAtEachStop) {
    SimTracker rig;
    auto& c = rig.controller;
    mission::Route route = mission::routeByName("short");
    route.stops = {{-1500, 0, "1"}};  // 0.3 m on from the start: one short drive
    ASSERT_TRUE(c.driveRoute(route, 150)) << c.lastError().toStdString();
    EXPECT_EQ(c.phase(), Phase::Driving);
    ASSERT_TRUE(rig.waitIdle(40000));
    ASSERT_EQ(c.stopsTracked(), 1) << c.lastProblem().toStdString();
    EXPECT_TRUE(stepsContain(c.steps(), "stop 1/1 (1) at (-1500, 0) mm: driving"));
    // The rover's odometry was recorded where it stopped, and the fix agrees with the truth.
    ASSERT_FALSE(c.odometry().isEmpty());
    EXPECT_NEAR(c.odometry().back().xMm, -1500, 80);
    const Eigen::Vector3d truth = c.simWorld()->trueLedBase(rosa::Led::Middle);
    for (const FixRow& row : c.fixes()) {
        if (row.led == rosa::Led::Middle) {
            EXPECT_LT((row.baseMm - truth).norm(), 20.0);
        }
    }
}

TEST(LedTracker, ThePtuTakenOverMidRouteEndsTheRouteAndStopsTheRover) {
    SimTracker rig;
    auto& c = rig.controller;
    mission::Route route = mission::routeByName("short");
    route.stops = {{-1500, 0, "1"}, {-2500, 0, "2"}, {-3000, 0, "3"}};
    ASSERT_TRUE(c.driveRoute(route, 150)) << c.lastError().toStdString();
    ASSERT_TRUE(rig.waitFixes(1)) << c.lastProblem().toStdString();
    // The drive to stop 2 (1 m: several seconds) is under way when the operator takes over.
    ASSERT_TRUE(QTest::qWaitFor([&] { return stepsContain(c.steps(), "stop 2/3 (2)"); }, 20000));
    c.takeOverPtu();
    ASSERT_TRUE(rig.waitIdle(5000)) << "the route did not end at once";
    EXPECT_EQ(c.stopsTracked(), 1);
    EXPECT_FALSE(stepsContain(c.steps(), "stop 2/3 (2) at (-2500, 0) mm: tracking"));
    EXPECT_FALSE(stepsContain(c.steps(), "stop 3/3"));
    // The rover stopped short of stop 2, and the PTU is back on the panel.
    const auto pose = c.simWorld()->trueRoverPose();
    ASSERT_TRUE(pose.has_value());
    EXPECT_GT(pose->xMm, -2400);
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Connected; }, 5000));
}

TEST(LedTracker, ExportsInTheBackgroundWithProgressOneAtATime) {
    SimTracker rig;
    auto& c = rig.controller;
    ASSERT_TRUE(rig.trackFixesAndStop(2));
    const int stops = c.stopsTracked();
    QSignalSpy progress(&c, &LedTrackerController::exportProgress);
    QSignalSpy finished(&c, &LedTrackerController::exportFinished);
    const QString folder = c.startExport(rig.dir.path());
    ASSERT_FALSE(folder.isEmpty()) << c.lastError().toStdString();
    // It returned with the export under way: nothing of it reached this thread yet.
    EXPECT_TRUE(c.exporting());
    EXPECT_EQ(finished.count(), 0);
    // One at a time, and the refusal says why.
    EXPECT_TRUE(c.startExport(rig.dir.path()).isEmpty());
    EXPECT_TRUE(c.lastError().contains("an export is being written"));
    // The controller's thread is free meanwhile: HALT goes through to the panel's PTU.
    c.haltEverything();
    ASSERT_TRUE(finished.wait(30000));
    EXPECT_FALSE(c.exporting());
    EXPECT_TRUE(finished.at(0).at(1).toString().isEmpty())
        << finished.at(0).at(1).toString().toStdString();
    EXPECT_EQ(finished.at(0).at(0).toString(), folder);
    // A progress report after each file: the two tables, then each stop's capture set.
    const int total = 2 + stops;
    ASSERT_EQ(progress.count(), total);
    for (int i = 0; i < total; ++i) {
        EXPECT_EQ(progress.at(i).at(0).toInt(), i + 1);
        EXPECT_EQ(progress.at(i).at(1).toInt(), total);
    }
    const fs::path out = folder.toStdString();
    EXPECT_TRUE(fs::exists(out / "fixes.csv"));
    char last[32];
    std::snprintf(last, sizeof last, "stop-%02d", stops);
    EXPECT_TRUE(fs::exists(out / "stops" / last / "capture.json"));
    // The next export goes elsewhere.
    const QString second = c.startExport(rig.dir.path());
    EXPECT_FALSE(second.isEmpty());
    EXPECT_NE(second, folder);
    EXPECT_TRUE(finished.wait(30000));
}

TEST(LedTracker, ARecordedRunOfItsOwnExportIsTrackedAgain) {
    QString folder;
    FixRow original;
    QTemporaryDir dir;
    {
        SimTracker rig;
        auto& c = rig.controller;
        ASSERT_TRUE(rig.trackFixesAndStop(1));
        for (const FixRow& row : c.fixes())
            if (row.led == rosa::Led::Middle && row.stop == 1)
                original = row;
        folder = c.exportTo(dir.path());
        ASSERT_FALSE(folder.isEmpty()) << c.lastError().toStdString();
    }
    // The recorded run: no simulated world, no hub, a PTU of its own.
    LedTrackerController c;
    c.setCalibration(rosa::testing::thesisCalibration());
    const fs::path link = fs::path(dir.path().toStdString()) / "ptu";
    auto unit = startPtu(link);
    ASSERT_TRUE(connectPanel(c, link));
    const fs::path stop1 = fs::path(folder.toStdString()) / "stops" / "stop-01";
    ASSERT_TRUE(c.connectCamera(Side::Left, recorded(stop1))) << c.lastError().toStdString();
    ASSERT_TRUE(c.connectCamera(Side::Right, recorded(stop1))) << c.lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.cameraConnected(Side::Right); }, 5000));
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.stopsTracked() >= 2 || c.phase() == Phase::Idle; }, 30000));
    EXPECT_GE(c.stopsTracked(), 2) << c.lastProblem().toStdString();
    EXPECT_FALSE(c.lastProblem().contains("ended after the next LED switch"))
        << c.lastProblem().toStdString();
    // The same frames give the same LED in the left camera's frame.
    bool found = false;
    for (const FixRow& row : c.fixes()) {
        if (row.led == rosa::Led::Middle) {
            EXPECT_LT((row.cameraMm - original.cameraMm).norm(), 5.0);
            found = true;
        }
    }
    EXPECT_TRUE(found);
    c.stopTracking();
    EXPECT_TRUE(QTest::qWaitFor([&] { return c.phase() == Phase::Idle; }, 10000));
}

TEST(LedTracker, StopsThatFailEveryTimeEndTrackingSayingWhy) {
    QTemporaryDir dir;
    const fs::path root = dir.path().toStdString();
    const fs::path run = renderRun(root / "away", false);
    LedTrackerController c;
    c.setCalibration(rosa::testing::thesisCalibration());
    auto unit = startPtu(root / "ptu");
    ASSERT_TRUE(connectPanel(c, root / "ptu"));
    ASSERT_TRUE(c.connectCamera(Side::Left, recorded(run)));
    ASSERT_TRUE(c.connectCamera(Side::Right, recorded(run)));
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.cameraConnected(Side::Right); }, 5000));
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    // Not "tracking" for ever with 0 stops: it ends, and says after how many and why.
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.phase() == Phase::Idle; }, 30000))
        << c.lastProblem().toStdString();
    EXPECT_EQ(c.stopsTracked(), 0);
    EXPECT_TRUE(c.lastProblem().contains(
        QStringLiteral("%1 stops in a row failed").arg(LedTrackerController::kMaxFailedStops)))
        << c.lastProblem().toStdString();
    EXPECT_TRUE(c.lastProblem().contains("middle LED was not found"))
        << c.lastProblem().toStdString();
}

TEST(LedTracker, APtuKilledTurnsItsLampRedAndThePanelRetriesUntilItIsBack) {
    QTemporaryDir dir;
    const fs::path root = dir.path().toStdString();
    const fs::path run = renderRun(root / "run");
    const fs::path link = root / "ptu";
    LedTrackerController c;
    c.setCalibration(rosa::testing::thesisCalibration());
    auto unit = startPtu(link);
    ASSERT_TRUE(connectPanel(c, link));
    EXPECT_EQ(c.ptuStatus().level, SourceStatus::Level::Live);
    // Killed while the panel holds it.
    unit.reset();
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.ptuStatus().level == SourceStatus::Level::Alarm; }, 10000))
        << c.ptuStatus().text.toStdString();
    unit = startPtu(link);
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.ptuStatus().level == SourceStatus::Level::Live; }, 10000))
        << c.ptuStatus().text.toStdString();

    // Killed while the tracker holds it: tracking ends, the lamp is red (not grey) and
    // says the panel retries; it gets the PTU back once the PTU is back.
    ASSERT_TRUE(c.connectCamera(Side::Left, recorded(run)));
    ASSERT_TRUE(c.connectCamera(Side::Right, recorded(run)));
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.cameraConnected(Side::Right); }, 5000));
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return stepsContain(c.steps(), "middle LED lit"); }, 10000));
    unit.reset();
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.phase() == Phase::Idle; }, 15000));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return c.ptuStatus().level == SourceStatus::Level::Alarm; }, 5000))
        << c.ptuStatus().text.toStdString();
    EXPECT_TRUE(c.ptuStatus().text.contains("retrying")) << c.ptuStatus().text.toStdString();
    // Still red a few retries later (not grey once the first retry failed).
    QTest::qWait(2500);
    EXPECT_EQ(c.ptuStatus().level, SourceStatus::Level::Alarm) << c.ptuStatus().text.toStdString();
    unit = startPtu(link);
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Connected; }, 10000));
    EXPECT_EQ(c.ptuStatus().level, SourceStatus::Level::Live) << c.ptuStatus().text.toStdString();
    // Its failure is not shown as news once it is back.
    EXPECT_FALSE(c.lastProblem().startsWith("PTU: ")) << c.lastProblem().toStdString();
}

TEST(LedTracker, CameraLampsStayGreenWhileTheTrackerHoldsTheCameras) {
    SimTracker rig;
    auto& c = rig.controller;
    ASSERT_TRUE(c.startTracking()) << c.lastError().toStdString();
    QStringList notLive;
    QTimer sample;
    QObject::connect(&sample, &QTimer::timeout, [&] {
        if (c.phase() != Phase::Tracking)
            return;
        for (Side side : {Side::Left, Side::Right}) {
            const SourceStatus st = c.cameraStatus(side);
            if (st.level != SourceStatus::Level::Live || st.stale)
                notLive << st.text;
        }
    });
    sample.start(50);
    ASSERT_TRUE(rig.waitFixes(2)) << c.lastProblem().toStdString();
    sample.stop();
    EXPECT_TRUE(notLive.isEmpty()) << notLive.join("; ").toStdString();
    // And a camera that fails while held is red at once, its last frame marked.
    c.simWorld()->leftCamera().unplug();
    ASSERT_TRUE(rig.waitIdle());
    const SourceStatus st = c.cameraStatus(Side::Left);
    EXPECT_EQ(st.level, SourceStatus::Level::Alarm);
    EXPECT_TRUE(st.stale);
    EXPECT_FALSE(c.view(Side::Left).image.empty());  // kept, shown as lost
}

TEST(LedTracker, AnIdleCameraWithoutFramesGoesStaleOnTheInjectedClock) {
    QTemporaryDir dir;
    const fs::path run = renderRun(fs::path(dir.path().toStdString()) / "run");
    ManualClock clock(TimePoint{} + std::chrono::hours(1));
    LedTrackerController c(nullptr, &clock);
    c.setCalibration(rosa::testing::thesisCalibration());
    ASSERT_TRUE(c.connectCamera(Side::Left, recorded(run)));
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.cameraFreshness(Side::Left).known(); }, 5000));
    EXPECT_EQ(c.cameraStatus(Side::Left).level, SourceStatus::Level::Live);
    EXPECT_FALSE(c.cameraStatus(Side::Left).stale);
    clock.advance(std::chrono::seconds(2));
    const SourceStatus st = c.cameraStatus(Side::Left);
    EXPECT_EQ(st.level, SourceStatus::Level::Waiting);
    EXPECT_TRUE(st.stale);
    EXPECT_TRUE(st.text.contains("no frame for 2.0 s")) << st.text.toStdString();
    // The right camera was never connected: not stale, just off.
    EXPECT_EQ(c.cameraStatus(Side::Right).level, SourceStatus::Level::Off);
    EXPECT_FALSE(c.cameraStatus(Side::Right).stale);
}

TEST(LedTracker, TheLastFixOverlaysAreTakenDownOnceThePtuTurns) {
    SimTracker rig;
    auto& c = rig.controller;
    ASSERT_TRUE(rig.trackFixesAndStop(1));
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return c.ptu()->state() == ptu::PtuController::State::Connected; }, 5000));
    ASSERT_FALSE(c.view(Side::Left).seen.empty());
    EXPECT_GE(c.view(Side::Left).overlayStop, 1);
    QSignalSpy moved(&c, &LedTrackerController::ptuMoved);
    const double before = c.ptu()->panDeg();
    c.ptu()->movePan(before + 10);
    ASSERT_TRUE(QTest::qWaitFor([&] { return c.view(Side::Left).seen.empty(); }, 10000));
    EXPECT_TRUE(c.view(Side::Right).epipolar.empty());
    EXPECT_TRUE(c.view(Side::Left).overlayNote.contains("the PTU turned"))
        << c.view(Side::Left).overlayNote.toStdString();
    // The map's field of view follows the panel's pan.
    ASSERT_TRUE(QTest::qWaitFor([&] { return std::abs(c.panDeg() - (before + 10)) < 0.2; }, 10000));
    EXPECT_GT(moved.count(), 0);
}

TEST(LedTracker, FindsTheInstalledCalibrationAndSaysWhereItLooked) {
    QTemporaryDir dir;
    const fs::path prefix = dir.path().toStdString();
    const auto candidates = defaultCalibrationCandidates(prefix / "bin");
    ASSERT_GE(candidates.size(), 2u);
    EXPECT_EQ(candidates[0].lexically_normal(),
              (prefix / "share" / "rosa" / "calib" / "thesis-lander.yaml").lexically_normal());
    EXPECT_EQ(candidates[1], prefix / "bin" / "data" / "calib" / "thesis-lander.yaml");
    // Nothing installed in this prefix: the first candidate is not found.
    const std::vector<fs::path> installedOnly{candidates[0], candidates[1]};
    EXPECT_FALSE(findCalibration(installedOnly).has_value());
    fs::create_directories(prefix / "share" / "rosa" / "calib");
    fs::copy_file(rosa::testing::sourceDir() / "data" / "calib" / "thesis-lander.yaml",
                  prefix / "share" / "rosa" / "calib" / "thesis-lander.yaml");
    const auto found = findCalibration(installedOnly);
    ASSERT_TRUE(found.has_value());
    LedTrackerController c;
    EXPECT_FALSE(c.hasCalibration());
    EXPECT_TRUE(c.loadCalibrationFile(QString::fromStdString(found->string())))
        << c.lastError().toStdString();
    EXPECT_TRUE(c.hasCalibration());
    // A bad file is refused naming it.
    const fs::path bad = prefix / "bad.yaml";
    std::ofstream(bad) << "not: a calibration\n";
    EXPECT_FALSE(c.loadCalibrationFile(QString::fromStdString(bad.string())));
    EXPECT_TRUE(c.lastError().contains("bad.yaml")) << c.lastError().toStdString();
}

}  // namespace
}  // namespace rosa::led_tracker_control
