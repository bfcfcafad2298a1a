#include "rendered.h"

#include "rosa/calibrate/views.h"
#include "rosa/testing/paths.h"

#include <gtest/gtest.h>

using namespace rosa;
using rosa::testing::boardSpec;
using rosa::testing::testBoard;
using rosa::testing::thesisCalibration;

TEST(PtuCalibration, FindsTheCameraOffsetFromTheAxesAndMakesViewsAgree) {
    // The truth: the thesis head, but its camera 190 mm further from the axes than the
    // chain the thesis measured (seed erratum 8).
    const calib::Calibration& nominal = thesisCalibration();
    calib::Calibration truth = nominal;
    const Eigen::Vector3d offsetInPtu(-150, 20, 115);
    truth.lander.T1 = nominal.lander.T1 - nominal.lander.R1 * offsetInPtu;
    const frames::LanderFrames truthFrames(truth.lander);
    ASSERT_NEAR((truthFrames.leftCameraCentreInPtu() -
                 frames::LanderFrames(nominal.lander).leftCameraCentreInPtu())
                    .norm(),
                offsetInPtu.norm(), 1e-6);

    const auto board = testBoard();
    const scene::ChessboardRenderer leftRenderer(truth.left), rightRenderer(truth.right);
    const Eigen::Isometry3d l2r = rosa::testing::leftToRight(truth);
    // The board fixed on the ground in front of the lander, seen square-on at pan 0, tilt -20.
    const Eigen::Isometry3d boardToBase =
        truthFrames.leftCameraToBase({0, -20}) *
        scene::boardFacing(truth.left, board, {420, 240}, 900, 0, 0);
    rosa::testing::TempDir dir;
    std::vector<std::filesystem::path> dirs;
    int n = 0;
    for (double pan : {-8.0, -3.0, 3.0, 8.0}) {
        for (double tilt : {-28.0, -20.0, -12.0}) {
            const frames::PtuAngles angles{pan, tilt};
            const Eigen::Isometry3d toLeft = truthFrames.baseToLeftCamera(angles) * boardToBase;
            calibrate::CalibrationView view;
            view.angles = angles;
            view.left = leftRenderer.render(board, toLeft, 10 + static_cast<uint64_t>(n));
            view.right = rightRenderer.render(board, l2r * toLeft, 50 + static_cast<uint64_t>(n));
            dirs.push_back(dir.path() / ("view" + std::to_string(n++)));
            calibrate::writeCalibrationView(dirs.back(), view);
        }
    }
    const auto views = calibrate::detectPtuViews(dirs, boardSpec(board));
    size_t seen = 0;
    for (const auto& v : views) {
        seen += v.left ? 1 : 0;
    }
    ASSERT_GE(seen, 8u);

    const auto result = calibrate::calibratePtu(views, boardSpec(board), nominal);
    EXPECT_GT(result.rmsBeforePx, 3.0);
    EXPECT_LT(result.rmsAfterPx, 0.5);
    // The camera's place relative to the axes, found to a few millimetres.
    EXPECT_LT((result.cameraCentreInPtuAfter - truthFrames.leftCameraCentreInPtu()).norm(), 5.0);
    // One point (the board's centre) seen from every orientation agrees after, not before.
    EXPECT_GT(result.before.maxPairMm, 30.0);
    EXPECT_LT(result.after.maxPairMm, 10.0);
    // The chain written keeps the measured T2 and T3.
    EXPECT_EQ(result.chain.T2, nominal.lander.T2);
    EXPECT_EQ(result.chain.T3, nominal.lander.T3);
    EXPECT_GT(result.covariance(3, 3), 0.0);
}

TEST(PtuCalibration, OneTiltIsNotEnough) {
    std::vector<calibrate::PtuView> views;
    for (int i = 0; i < 8; ++i) {
        calibrate::PtuView v;
        v.source = "v" + std::to_string(i);
        v.angles = {i * 3.0, -20};
        v.left = calibrate::Corners(54);
        views.push_back(v);
    }
    try {
        calibrate::calibratePtu(views, boardSpec(testBoard()), thesisCalibration());
        FAIL();
    } catch (const calibrate::CalibrateError& e) {
        EXPECT_NE(std::string(e.what()).find("tilt"), std::string::npos) << e.what();
    }
}

TEST(WorldCalibration, RecoversTable4FromOneBoardImage) {
    // The board where Table 4 puts it relative to the initial left camera, but nearer, so
    // that the small test board fills part of the image.
    const calib::Calibration& truth = thesisCalibration();
    const auto board = testBoard();
    Eigen::Isometry3d pose = scene::boardFacing(truth.left, board, {300, 260}, 800, 15, -25);
    const scene::ChessboardRenderer renderer(truth.left);
    const auto corners = calibrate::detectBoard(renderer.render(board, pose, 77), boardSpec(board));
    ASSERT_TRUE(corners);
    const auto w = calibrate::calibrateWorld(*corners, boardSpec(board), truth.left);
    EXPECT_LT(w.rmsPx, 0.2);
    EXPECT_LT(Eigen::AngleAxisd(w.R1 * pose.linear().transpose()).angle() * 180 / M_PI, 0.2);
    EXPECT_LT((w.T1 - pose.translation()).norm(), 3.0);
}
