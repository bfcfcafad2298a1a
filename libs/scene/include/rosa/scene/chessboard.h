#pragma once
// Rendered chessboards with a known truth, for the calibration tests and evaluation
// (docs/calibration.md): a flat board of squares with a white border seen through a
// camera's true lens (distortion included), each pixel integrated over its footprint on
// the board, lit unevenly, blurred by a Gaussian PSF, with shot and read noise, 8 bits.

#include "rosa/calib/calibration.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace rosa::scene {

// cols x rows inner corners (OpenCV's pattern size), squares of squareMm.
struct ChessboardSpec {
    int cols = 9;
    int rows = 6;
    double squareMm = 40;
    double borderSquares = 0.75;  // white border around the squares
};

// Inner corner (i, j) sits at (i * square, j * square, 0) in the board frame, corners
// listed row by row (i fastest), the order rosa::calibrate's detector returns them in.
std::vector<Eigen::Vector3d> chessboardCorners(const ChessboardSpec& board);

struct ChessboardRealism {
    double whiteDn = 190;
    double blackDn = 30;
    double backgroundDn = 80;
    double lightGradient = 0.2;  // relative change of the light from one image side to the other
    double vignetting = 0.15;    // relative loss at the image corners
    double psfSigmaPx = 0.7;
    double readNoiseDn = 1.5;
    double electronsPerDn = 20;  // shot noise: variance = level / electronsPerDn
};

class ChessboardRenderer {
  public:
    explicit ChessboardRenderer(const calib::CameraModel& camera, ChessboardRealism realism = {});

    // One 8-bit grey frame of the board with `boardToCamera` (P_camera = T * P_board).
    // The same seed gives the same noise.
    cv::Mat render(const ChessboardSpec& board, const Eigen::Isometry3d& boardToCamera,
                   uint64_t seed) const;

    // The true (distorted) pixels of the inner corners, in chessboardCorners() order.
    std::vector<Eigen::Vector2d> cornerPixels(const ChessboardSpec& board,
                                              const Eigen::Isometry3d& boardToCamera) const;

    const calib::CameraModel& camera() const { return camera_; }

  private:
    calib::CameraModel camera_;
    ChessboardRealism realism_;
    cv::Mat rays_;  // undistorted normalized ray (x, y) of every pixel centre, CV_64FC2
};

// Board poses (board -> camera) that a careful operator holds for one camera's calibration:
// the board's centre on a grid of image positions reaching the corners, at distances
// nearMm to farMm, turned up to ~35 deg about both axes; `count` poses, deterministic in
// `seed`. Every pose keeps the whole board in the image.
std::vector<Eigen::Isometry3d> calibrationPoses(const calib::CameraModel& camera,
                                                const ChessboardSpec& board, int count,
                                                uint64_t seed, double nearMm = 550,
                                                double farMm = 1100);

// A board pose `distanceMm` in front of the camera, its centre on `pixel`, turned by
// yawDeg about the image's vertical axis and pitchDeg about its horizontal axis.
Eigen::Isometry3d boardFacing(const calib::CameraModel& camera, const ChessboardSpec& board,
                              const Eigen::Vector2d& pixel, double distanceMm, double yawDeg,
                              double pitchDeg);

// True when every corner of `board` lands inside the image with `marginPx` to spare.
bool boardInImage(const calib::CameraModel& camera, const ChessboardSpec& board,
                  const Eigen::Isometry3d& boardToCamera, double marginPx = 8);

}  // namespace rosa::scene
