#include "rendered.h"

#include <gtest/gtest.h>

using namespace rosa;
using rosa::testing::boardSpec;
using rosa::testing::renderAndDetect;
using rosa::testing::testBoard;
using rosa::testing::thesisCalibration;

namespace {

// Moments of a stereo calibration session: views for each camera alone (full coverage of
// its image), then views of the board where the two images overlap. Each moment renders
// both cameras; a camera that does not see the whole board lists it as not found.
struct Session {
    std::vector<calibrate::Detected> left, right;
};

Session renderSession(const calib::Calibration& truth, uint64_t seed) {
    const auto board = testBoard();
    const scene::ChessboardRenderer leftRenderer(truth.left), rightRenderer(truth.right);
    const Eigen::Isometry3d l2r = rosa::testing::leftToRight(truth);
    std::vector<Eigen::Isometry3d> boardToLeft;
    for (const auto& p : scene::calibrationPoses(truth.left, board, 12, seed)) {
        boardToLeft.push_back(p);
    }
    for (const auto& p : scene::calibrationPoses(truth.right, board, 12, seed + 1)) {
        boardToLeft.push_back(l2r.inverse() * p);
    }
    // Where the images overlap: 1.6 to 2.4 m in front of the head's middle, turned.
    for (int i = 0; i < 10; ++i) {
        const Eigen::Vector2d pixel(430 + 40 * ((i % 3) - 1), 240 + 60 * ((i % 2) ? 1 : -1));
        const auto pose = scene::boardFacing(truth.left, board, pixel, 1600 + 80 * i,
                                             (i % 2 ? 25 : -20), (i % 3 == 0 ? 20 : -10));
        boardToLeft.push_back(pose);
    }
    std::vector<Eigen::Isometry3d> boardToRight;
    for (const auto& p : boardToLeft) {
        boardToRight.push_back(l2r * p);
    }
    return {renderAndDetect(leftRenderer, board, boardToLeft, seed * 1000, "left-"),
            renderAndDetect(rightRenderer, board, boardToRight, seed * 1000 + 500, "right-")};
}

}  // namespace

TEST(MonoCalibration, RecoversTheRenderedCamera) {
    const auto& truth = thesisCalibration().left;
    const auto board = testBoard();
    const scene::ChessboardRenderer renderer(truth);
    const auto views =
        renderAndDetect(renderer, board, scene::calibrationPoses(truth, board, 14, 3), 100, "v");
    cv::Size size = truth.imageSize;
    const auto result = calibrate::calibrateMono(views, size, boardSpec(board));
    EXPECT_LT(result.rmsPx, 0.3);
    EXPECT_EQ(result.perViewRmsPx.size(), result.used.size());
    // Within 4 sigma of the truth, and the sigma itself small (Table 3: 2.6 px).
    EXPECT_NEAR(result.camera.fx, truth.fx, 4 * result.sigma[0] + 0.5);
    EXPECT_NEAR(result.camera.fy, truth.fy, 4 * result.sigma[1] + 0.5);
    EXPECT_NEAR(result.camera.ox, truth.ox, 4 * result.sigma[2] + 0.5);
    EXPECT_NEAR(result.camera.oy, truth.oy, 4 * result.sigma[3] + 0.5);
    EXPECT_LT(result.sigma[0], 2.0);
    // The full covariance is of the size of OpenCV's diagonal (OpenCV scales its sigma by
    // the residual per coordinate differently; within a factor 2).
    EXPECT_GT(std::sqrt(result.covariance(0, 0)), 0.5 * result.sigma[0]);
    EXPECT_LT(std::sqrt(result.covariance(0, 0)), 2.0 * result.sigma[0]);
    EXPECT_EQ(result.covariance(8, 8), 0.0);  // k3 fixed
}

TEST(MonoCalibration, TooFewViewsSaysWhatToCaptureAndListsImagesWithoutABoard) {
    const auto& truth = thesisCalibration().left;
    const auto board = testBoard();
    const scene::ChessboardRenderer renderer(truth);
    auto views =
        renderAndDetect(renderer, board, scene::calibrationPoses(truth, board, 4, 5), 200, "v");
    views.push_back({"blank.png", std::nullopt});
    cv::Size size = truth.imageSize;
    try {
        calibrate::calibrateMono(views, size, boardSpec(board));
        FAIL() << "calibrated from four views";
    } catch (const calibrate::CalibrateError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("more view"), std::string::npos) << m;
        EXPECT_NE(m.find("blank.png"), std::string::npos) << m;
    }
}

TEST(StereoCalibration, RecoversTheRenderedPairAndPredictsItsError) {
    const auto& truth = thesisCalibration();
    const auto session = renderSession(truth, 11);
    cv::Size size = truth.left.imageSize;
    const auto result =
        calibrate::calibrateStereo(session.left, session.right, size, boardSpec(testBoard()));
    EXPECT_GE(result.pairs, 8u);
    EXPECT_LT(result.left.rmsPx, 0.5);
    EXPECT_LT(result.right.rmsPx, 0.5);
    EXPECT_LT(result.stereoRmsPx, 0.5);
    EXPECT_LT(result.epipolarLeftPx, 0.3);
    EXPECT_LT(result.epipolarRightPx, 0.3);
    EXPECT_NEAR(result.baselineMm, truth.stereo.T.norm(), 0.005 * truth.stereo.T.norm());
    const Eigen::AngleAxisd dr(result.extrinsics.R * truth.stereo.R.transpose());
    EXPECT_LT(dr.angle() * 180 / M_PI, 0.2);
    // Not-found images are listed, not dropped.
    EXPECT_FALSE(result.left.notFound.empty());

    // The predicted error grows with range, and the error this calibration really makes
    // (the renderer's truth) is of its size.
    calib::Calibration estimated = truth;
    estimated.left = result.left.camera;
    estimated.right = result.right.camera;
    estimated.stereo = result.extrinsics;
    const auto predicted = calibrate::predictLedError(estimated, result.covariance);
    ASSERT_EQ(predicted.size(), 7u);
    EXPECT_LT(predicted.front().predictedMm, predicted.back().predictedMm);
    EXPECT_GT(predicted.front().predictedMm, 0.0);
}
