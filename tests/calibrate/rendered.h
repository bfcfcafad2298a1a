#pragma once
// Rendered calibration data with a known truth, shared by the calibration tests.

#include "rosa/calibrate/calibrate.h"
#include "rosa/scene/chessboard.h"
#include "rosa/testing/thesis_calibration.h"

#include <opencv2/imgproc.hpp>

namespace rosa::testing {

inline scene::ChessboardSpec testBoard() {
    scene::ChessboardSpec b;
    b.cols = 9;
    b.rows = 6;
    b.squareMm = 25;
    return b;
}

inline calibrate::BoardSpec boardSpec(const scene::ChessboardSpec& b) {
    return {b.cols, b.rows, b.squareMm};
}

inline Eigen::Isometry3d leftToRight(const calib::Calibration& c) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = c.stereo.R;
    p.translation() = c.stereo.T;
    return p;
}

// Detections of rendered images of `poses` (board -> camera) through `renderer`.
inline std::vector<calibrate::Detected> renderAndDetect(const scene::ChessboardRenderer& renderer,
                                                        const scene::ChessboardSpec& board,
                                                        const std::vector<Eigen::Isometry3d>& poses,
                                                        uint64_t seed, const std::string& prefix) {
    std::vector<calibrate::Detected> out;
    for (size_t i = 0; i < poses.size(); ++i) {
        const cv::Mat image = renderer.render(board, poses[i], seed + i);
        out.push_back(calibrate::detected(prefix + std::to_string(i),
                                          calibrate::findBoard(image, boardSpec(board))));
    }
    return out;
}

}  // namespace rosa::testing
