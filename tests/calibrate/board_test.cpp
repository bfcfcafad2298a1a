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
    // Corners in the renderer's order (canonicalOrder(): the board's black-ended diagonal
    // first), and found to a small fraction of a pixel through blur, noise and uneven light.
    EXPECT_LT(std::sqrt(sum / static_cast<double>(truth.size())), 0.1);
}

namespace {

// The board turned 180 deg about its normal through its centre.
Eigen::Isometry3d turnedHalfway(const scene::ChessboardSpec& board) {
    const Eigen::Vector3d centre((board.cols - 1) * board.squareMm / 2,
                                 (board.rows - 1) * board.squareMm / 2, 0);
    Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
    flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    flip.translation() = centre - flip.linear() * centre;
    return flip;
}

double rmsFromTruth(const std::vector<cv::Point2f>& corners,
                    const std::vector<Eigen::Vector2d>& truth) {
    double sum = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
        sum += (Eigen::Vector2d(corners[i].x, corners[i].y) - truth[i]).squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(truth.size()));
}

}  // namespace

// A 9x6 board (10 x 7 squares) has a black end and a white end to its diagonal: turned
// upside down, or on its side, it keeps its own numbering (the old rule renumbered it
// from the image's top-left, so two cameras could disagree; issue 18).
TEST(Chessboard, UpsideDownOrSidewaysBoardKeepsItsOwnNumbering) {
    const auto& cam = thesisCalibration().left;
    const scene::ChessboardRenderer renderer(cam);
    const auto board = testBoard();
    const Eigen::Isometry3d pose = scene::boardFacing(cam, board, {320, 240}, 700, 10, 5);
    Eigen::Isometry3d sideways = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d centre((board.cols - 1) * board.squareMm / 2,
                                 (board.rows - 1) * board.squareMm / 2, 0);
    sideways.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    sideways.translation() = centre - sideways.linear() * centre;
    for (const auto& turn : {turnedHalfway(board), sideways}) {
        const auto found =
            calibrate::findBoard(renderer.render(board, pose * turn, 2), boardSpec(board));
        ASSERT_TRUE(found);
        EXPECT_TRUE(found->orientedByColour);
        EXPECT_LT(rmsFromTruth(found->corners, renderer.cornerPixels(board, pose * turn)), 0.1);
    }
    // Both detectors, the same corners.
    const cv::Mat image = renderer.render(board, pose * turnedHalfway(board), 3);
    const auto sb = calibrate::findBoard(image, boardSpec(board), calibrate::Detector::SectorBased);
    const auto classic =
        calibrate::findBoard(image, boardSpec(board), calibrate::Detector::Classic);
    ASSERT_TRUE(sb && classic);
    EXPECT_LT(
        rmsFromTruth(classic->corners, renderer.cornerPixels(board, pose * turnedHalfway(board))),
        0.1);
}

// An 8x6 board looks the same turned 180 deg: numbered from the end nearer the image's
// top-left (and the stereo step makes each pair agree).
TEST(Chessboard, SymmetricBoardIsNumberedFromTheImageTopLeft) {
    const auto& cam = thesisCalibration().left;
    const scene::ChessboardRenderer renderer(cam);
    auto board = testBoard();
    board.cols = 8;
    EXPECT_TRUE(calibrate::isSymmetric(boardSpec(board)));
    EXPECT_FALSE(calibrate::isSymmetric(boardSpec(testBoard())));
    const Eigen::Isometry3d pose = scene::boardFacing(cam, board, {320, 240}, 700, 10, 5);
    const auto found = calibrate::findBoard(renderer.render(board, pose * turnedHalfway(board), 2),
                                            boardSpec(board));
    ASSERT_TRUE(found);
    EXPECT_FALSE(found->orientedByColour);
    EXPECT_LT(found->corners.front().x + found->corners.front().y,
              found->corners.back().x + found->corners.back().y);
    EXPECT_LT(rmsFromTruth(found->corners, renderer.cornerPixels(board, pose)), 0.1);
}

// orientPairs: a pair oriented by the image rule is turned to agree with its partner.
TEST(Chessboard, PairsAgreeWhereTheColoursCannotTell) {
    std::vector<cv::Point2f> a{{10, 10}, {20, 10}, {30, 12}}, reversed(a.rbegin(), a.rend());
    calibrate::Detected l, r;
    l.source = "l";
    l.corners = a;
    r.source = "r";
    r.corners = reversed;
    std::vector<calibrate::Detected> left{l}, right{r};
    EXPECT_EQ(calibrate::orientPairs(left, right), 1u);
    EXPECT_EQ(right[0].corners->front(), a.front());
    // The colours decided the right one: the left one turns.
    right[0].corners = reversed;
    right[0].orientedByColour = true;
    EXPECT_EQ(calibrate::orientPairs(left, right), 1u);
    EXPECT_EQ(left[0].corners->front(), reversed.front());
    // Both decided by the colours: left alone (a camera may be mounted upside down).
    left[0].orientedByColour = true;
    left[0].corners = a;
    EXPECT_EQ(calibrate::orientPairs(left, right), 0u);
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
