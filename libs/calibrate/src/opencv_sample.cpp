#include "rosa/calibrate/opencv_sample.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace rosa::calibrate {

std::optional<std::vector<cv::Point2f>> sampleDetect(const cv::Mat& grey, const BoardSpec& board) {
    if (grey.empty() || grey.type() != CV_8UC1) {
        throw CalibrateError("sampleDetect: expected an 8-bit grey image");
    }
    const cv::Size pattern(board.cols, board.rows);
    std::vector<cv::Point2f> corners;
    for (int scale = 1; scale <= 2; ++scale) {
        cv::Mat image = grey;
        if (scale > 1) {
            cv::resize(grey, image, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
        }
        if (cv::findChessboardCorners(
                image, pattern, corners,
                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
            for (auto& c : corners) {
                c *= 1.0f / static_cast<float>(scale);
            }
            cv::cornerSubPix(
                grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
            return corners;
        }
    }
    return std::nullopt;
}

SampleStereo sampleStereoCalibrate(const std::vector<std::vector<cv::Point2f>>& left,
                                   const std::vector<std::vector<cv::Point2f>>& right,
                                   cv::Size imageSize, const BoardSpec& board) {
    if (left.size() != right.size() || left.size() < 2) {
        throw CalibrateError("sampleStereoCalibrate: needs two or more pairs");
    }
    const std::vector<std::vector<cv::Point3f>> objects(left.size(), boardPoints(board));
    cv::Mat k[2], d[2], r, t, e, f;
    k[0] = cv::initCameraMatrix2D(objects, left, imageSize, 0);
    k[1] = cv::initCameraMatrix2D(objects, right, imageSize, 0);
    SampleStereo out;
    out.pairs = left.size();
    out.rmsPx = cv::stereoCalibrate(
        objects, left, right, k[0], d[0], k[1], d[1], imageSize, r, t, e, f,
        cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS |
            cv::CALIB_SAME_FOCAL_LENGTH | cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 |
            cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
    out.baseline = cv::norm(t);
    // The sample's check, as it computes it: each corner's distance from the epipolar line
    // of its partner, both directions added, averaged over the corners.
    double err = 0;
    size_t points = 0;
    for (size_t i = 0; i < left.size(); ++i) {
        std::vector<cv::Point2f> ideal[2];
        std::vector<cv::Vec3f> lines[2];
        const std::vector<cv::Point2f>* pts[2] = {&left[i], &right[i]};
        for (int c = 0; c < 2; ++c) {
            cv::undistortPoints(*pts[c], ideal[c], k[c], d[c], cv::Mat(), k[c]);
            cv::computeCorrespondEpilines(ideal[c], c + 1, f, lines[c]);
        }
        // (The sample undistorts in place, so its error is on the undistorted corners.)
        for (size_t j = 0; j < left[i].size(); ++j) {
            err += std::abs(ideal[0][j].x * lines[1][j][0] + ideal[0][j].y * lines[1][j][1] +
                            lines[1][j][2]) +
                   std::abs(ideal[1][j].x * lines[0][j][0] + ideal[1][j].y * lines[0][j][1] +
                            lines[0][j][2]);
        }
        points += left[i].size();
    }
    out.epipolarPx = err / static_cast<double>(points);
    return out;
}

}  // namespace rosa::calibrate
