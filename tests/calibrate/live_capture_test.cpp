// Capturing calibration views live: the simulated stereo head in front of the calibration's
// world board, the real PTU driver against the PTU simulator on a pty, views written as
// capture sets with the angles the PTU really reached, and the session saying which views
// found the board and what to capture next.
#include "rosa/calibrate/live_capture.h"

#include <gtest/gtest.h>

#include "rosa/ptu/simulator.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

using namespace rosa;

TEST(LiveCapture, PtuViewsOfTheWorldBoardWithTheirAngles) {
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    ptu::Simulator simulator(ptu::SimulatorConfig{}, SteadyClock::instance());
    auto driver = ptu::Driver::openPort(simulator.devicePath());
    scene::ChessboardSpec spec;
    const Eigen::Isometry3d boardToBase = calibrate::worldBoardToBase(calibration);
    const auto angles = [&] {
        const ptu::SimulatorState s = simulator.state();
        const double deg = ptu::geometryFor(simulator.config().model).arcsecPerPosition / 3600;
        return frames::PtuAngles{s.panPosition * deg, s.tiltPosition * deg};
    };
    calibrate::SimulatedBoardCamera left(calibration, capture::Camera::Left, spec, boardToBase,
                                         angles);
    calibrate::SimulatedBoardCamera right(calibration, capture::Camera::Right, spec, boardToBase,
                                          angles);
    rosa::testing::TempDir dir;
    calibrate::CaptureSession session(dir.path() / "views", calibrate::BoardSpec{9, 6, 40},
                                      left.frameSize());
    // Two orientations that see the board, one that looks over it.
    const std::vector<frames::PtuAngles> plan{{-10, -15}, {10, -15}, {0, 10}};
    int heard = 0;
    const auto views =
        calibrate::capturePtuViews(left, right, *driver, plan, session, SteadyClock::instance(),
                                   [&](const calibrate::LiveView&) { ++heard; });
    ASSERT_EQ(views.size(), 3u);
    EXPECT_EQ(heard, 3);
    for (std::size_t i = 0; i < views.size(); ++i) {
        EXPECT_NEAR(views[i].angles.panDeg, plan[i].panDeg, 0.05);
        EXPECT_NEAR(views[i].angles.tiltDeg, plan[i].tiltDeg, 0.05);
        const calibrate::CalibrationView read = calibrate::readCalibrationView(views[i].added.dir);
        EXPECT_NEAR(read.angles.panDeg, plan[i].panDeg, 0.05);
        EXPECT_FALSE(read.left.empty());
    }
    EXPECT_TRUE(views[0].added.leftFound);
    EXPECT_TRUE(views[1].added.leftFound);
    EXPECT_FALSE(views[2].added.leftFound);  // listed, never dropped
    const nlohmann::json status = session.status();
    EXPECT_EQ(status["views"], 3);
    EXPECT_FALSE(status["not_found"].empty());
    EXPECT_FALSE(status["left"]["missing"].empty());  // says what to capture next
    // A view past the PTU's limits is refused before the PTU moves.
    const long before = simulator.state().panPosition;
    EXPECT_THROW(calibrate::capturePtuViews(left, right, *driver, {{170, 0}}, session,
                                            SteadyClock::instance()),
                 ptu::LimitError);
    EXPECT_EQ(simulator.state().panPosition, before);
}

TEST(LiveCapture, APlanIsAGridAndNonsenseIsRefused) {
    const auto plan = calibrate::ptuPlan(-20, 20, 10, -40, -20, 10);
    EXPECT_EQ(plan.size(), 15u);
    EXPECT_EQ(plan.front().panDeg, -20);
    EXPECT_EQ(plan.back().tiltDeg, -20);
    EXPECT_THROW(calibrate::ptuPlan(0, 10, 0, 0, 0, 1), calibrate::CalibrateError);
    EXPECT_THROW(calibrate::ptuPlan(0, 1e308, 1e-300, 0, 0, 1), calibrate::CalibrateError);
    EXPECT_THROW(calibrate::ptuPlan(std::nan(""), 0, 1, 0, 0, 1), calibrate::CalibrateError);
}
