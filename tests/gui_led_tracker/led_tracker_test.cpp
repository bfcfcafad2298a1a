// The LED Tracker's controller driven without its window against the simulated world:
// tracking started and stopped, a camera unplugged mid-run, the PTU taken over by hand,
// the export written (and never over an earlier one).

#include <gtest/gtest.h>

#include <QTemporaryDir>
#include <QTest>

#include <filesystem>
#include <fstream>

#include "rosa/led_tracker_control/controller.h"
#include "rosa/mission/sim_world.h"
#include "rosa/ptu_control/ptu_controller.h"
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
    QTemporaryDir dir;
    LedTrackerController controller;
};

bool stepsContain(const QStringList& steps, const QString& text) {
    for (const QString& s : steps)
        if (s.contains(text))
            return true;
    return false;
}

TEST(LedTracker, RefusesToTrackWithoutCamerasPtuAndHubSayingWhat) {
    LedTrackerController controller;
    EXPECT_FALSE(controller.startTracking());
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

}  // namespace
}  // namespace rosa::led_tracker_control
