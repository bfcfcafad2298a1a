#include "rendered.h"

#include "rosa/calibrate/views.h"
#include "rosa/testing/paths.h"

#include <gtest/gtest.h>

using namespace rosa;
using rosa::testing::boardSpec;
using rosa::testing::testBoard;
using rosa::testing::thesisCalibration;

TEST(Chessboard, DetectedCornersSitOnTheRenderedTruth) {
    const auto& cam = thesisCalibration().left;
    const scene::ChessboardRenderer renderer(cam);
    const auto board = testBoard();
    const auto pose = scene::boardFacing(cam, board, {400, 300}, 700, 25, -10);
    ASSERT_TRUE(scene::boardInImage(cam, board, pose));
    const auto corners = calibrate::detectBoard(renderer.render(board, pose, 1), boardSpec(board));
    ASSERT_TRUE(corners);
    const auto truth = renderer.cornerPixels(board, pose);
    ASSERT_EQ(corners->size(), truth.size());
    double sum = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
        sum += (Eigen::Vector2d((*corners)[i].x, (*corners)[i].y) - truth[i]).squaredNorm();
    }
    // Corners in the renderer's order (the detector's 180 deg ambiguity resolved), and
    // found to a small fraction of a pixel through blur, noise and uneven light.
    EXPECT_LT(std::sqrt(sum / static_cast<double>(truth.size())), 0.1);
}

TEST(Chessboard, UpsideDownBoardKeepsTheImageTopLeftFirst) {
    const auto& cam = thesisCalibration().left;
    const scene::ChessboardRenderer renderer(cam);
    const auto board = testBoard();
    Eigen::Isometry3d pose = scene::boardFacing(cam, board, {320, 240}, 700, 10, 5);
    const Eigen::Vector3d centre((board.cols - 1) * board.squareMm / 2,
                                 (board.rows - 1) * board.squareMm / 2, 0);
    // Turned 180 deg about its normal through its centre: the same pattern, numbered from
    // the other end by the renderer, but the detector still starts at the image top-left.
    Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
    flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    flip.translation() = centre - flip.linear() * centre;
    const auto corners =
        calibrate::detectBoard(renderer.render(board, pose * flip, 2), boardSpec(board));
    ASSERT_TRUE(corners);
    EXPECT_LT(corners->front().x + corners->front().y, corners->back().x + corners->back().y);
}

TEST(Chessboard, NoBoardIsNotFound) {
    const cv::Mat grey(480, 640, CV_8U, cv::Scalar(90));
    EXPECT_FALSE(calibrate::detectBoard(grey, {9, 6, 25}));
}

TEST(Chessboard, BoardTextIsChecked) {
    EXPECT_EQ(calibrate::parseBoard("9x6", 25).cols, 9);
    EXPECT_THROW(calibrate::parseBoard("9by6", 25), calibrate::CalibrateError);
    EXPECT_THROW(calibrate::parseBoard("7x7", 25), calibrate::CalibrateError);
    EXPECT_THROW(calibrate::parseBoard("9x6", -1), calibrate::CalibrateError);
}

TEST(Coverage, SaysWhatToCaptureNext) {
    const auto& cam = thesisCalibration().left;
    const scene::ChessboardRenderer renderer(cam);
    const auto board = testBoard();
    calibrate::Coverage coverage(cam.imageSize, boardSpec(board));
    // Only square-on views in the middle of the image.
    for (int i = 0; i < 3; ++i) {
        const auto pose = scene::boardFacing(cam, board, {320, 240}, 700 + 50 * i, 0, 0);
        coverage.add(
            *calibrate::detectBoard(renderer.render(board, pose, 3 + i), boardSpec(board)));
    }
    const auto missing = coverage.missing(10);
    const auto has = [&](const std::string& word) {
        return std::any_of(missing.begin(), missing.end(),
                           [&](const std::string& m) { return m.find(word) != std::string::npos; });
    };
    EXPECT_TRUE(has("7 more view"));
    EXPECT_TRUE(has("top-left"));
    EXPECT_TRUE(has("bottom-right"));
    EXPECT_TRUE(has("left or right"));
    EXPECT_TRUE(has("forwards or backwards"));
    EXPECT_FALSE(coverage.cornersCovered());

    // The planned poses cover what a calibration needs.
    calibrate::Coverage full(cam.imageSize, boardSpec(board));
    for (const auto& pose : scene::calibrationPoses(cam, board, 14, 7)) {
        const auto c = calibrate::detectBoard(renderer.render(board, pose, 9), boardSpec(board));
        if (c) {
            full.add(*c);
        }
    }
    EXPECT_TRUE(full.missing(10).empty()) << full.toJson(10).dump();
}

TEST(CalibrationView, RoundTripsThroughTheCaptureSetFormat) {
    rosa::testing::TempDir dir;
    calibrate::CalibrationView view;
    view.angles = {12.5, -20};
    view.left = cv::Mat(480, 640, CV_8U, cv::Scalar(10));
    view.right = cv::Mat(480, 640, CV_8U, cv::Scalar(20));
    view.truth["board_to_base"] = {1, 2, 3};
    calibrate::writeCalibrationView(dir.path() / "v1", view);
    const auto back = calibrate::readCalibrationView(dir.path() / "v1");
    EXPECT_DOUBLE_EQ(back.angles.panDeg, 12.5);
    EXPECT_DOUBLE_EQ(back.angles.tiltDeg, -20);
    EXPECT_EQ(back.left.at<uint8_t>(5, 5), 10);
    EXPECT_EQ(back.right.at<uint8_t>(5, 5), 20);
    EXPECT_EQ(back.truth["purpose"], "calibration-view");
    // Never over an existing view.
    EXPECT_THROW(calibrate::writeCalibrationView(dir.path() / "v1", view),
                 calibrate::CalibrateError);
    EXPECT_THROW(calibrate::readCalibrationView(dir.path() / "missing"), calibrate::CalibrateError);
}

TEST(CaptureSession, WritesEveryViewAndKeepsCoverage) {
    rosa::testing::TempDir dir;
    const auto& cam = thesisCalibration().left;
    const scene::ChessboardRenderer renderer(cam);
    const auto board = testBoard();
    calibrate::CaptureSession session(dir.path(), boardSpec(board), cam.imageSize);
    const auto pose = scene::boardFacing(cam, board, {320, 240}, 700, 25, 0);
    const auto a = session.add(renderer.render(board, pose, 1),
                               cv::Mat(480, 640, CV_8U, cv::Scalar(50)), {0, -20});
    EXPECT_TRUE(a.leftFound);
    EXPECT_FALSE(a.rightFound);
    const auto b = session.add(cv::Mat(480, 640, CV_8U, cv::Scalar(50)), cv::Mat(), {5, -20});
    EXPECT_FALSE(b.leftFound);
    const auto status = session.status();
    EXPECT_EQ(status["views"], 2);
    EXPECT_EQ(status["left"]["views"], 1);
    ASSERT_EQ(status["not_found"].size(), 1u);
    EXPECT_EQ(status["not_found"][0], b.dir.string());
    // Both written, with their angles.
    EXPECT_DOUBLE_EQ(calibrate::readCalibrationView(b.dir).angles.panDeg, 5);
    EXPECT_FALSE(calibrate::readCalibrationView(a.dir).right.empty());
}
