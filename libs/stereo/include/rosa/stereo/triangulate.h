#pragma once
// Stereo triangulation in the left camera frame (thesis section 4.1.2, and better).

#include "rosa/calib/calibration.h"

#include <Eigen/Core>

namespace rosa::stereo {

enum class Method {
    Thesis,       // eq. 4.12-4.15 on the raw centroids: lens distortion ignored
    Undistorted,  // the same linear least squares on undistorted centroids
    Refined,      // Undistorted, then Gauss-Newton on the reprojection error (full model)
};
const char* toString(Method method);

struct StereoPoint {
    Eigen::Vector3d leftCamera = Eigen::Vector3d::Zero();  // mm, left camera frame
    // RMS reprojection error per image point under the full (distorted) camera model, px.
    double residualPx = 0;
};

// Eq. 4.12-4.15 (with erratum 5, T_zs, and the right-hand side's sign as the projection
// equations give it, see docs/seed-errata.md) on pixel coordinates of the ideal pinhole
// model: A X = b solved in the least-squares sense (QR, same minimum as (A'A)^-1 A'b).
Eigen::Vector3d linearLeastSquares(const calib::CameraModel& left, const calib::CameraModel& right,
                                   const calib::StereoExtrinsics& stereo,
                                   const Eigen::Vector2d& leftPixel,
                                   const Eigen::Vector2d& rightPixel);

class Triangulator {
  public:
    explicit Triangulator(const calib::Calibration& calibration);

    StereoPoint triangulate(const Eigen::Vector2d& leftPixel, const Eigen::Vector2d& rightPixel,
                            Method method = Method::Refined) const;

    // Distorted pixels of a point in the left camera frame.
    Eigen::Vector2d projectLeft(const Eigen::Vector3d& leftCamera) const;
    Eigen::Vector2d projectRight(const Eigen::Vector3d& leftCamera) const;
    double residualPx(const Eigen::Vector3d& leftCamera, const Eigen::Vector2d& leftPixel,
                      const Eigen::Vector2d& rightPixel) const;

    // Pixel coordinates the ideal pinhole camera would have seen (undistorted).
    Eigen::Vector2d idealLeft(const Eigen::Vector2d& pixel) const;
    Eigen::Vector2d idealRight(const Eigen::Vector2d& pixel) const;

  private:
    Eigen::Vector3d refine(Eigen::Vector3d x, const Eigen::Vector2d& leftPixel,
                           const Eigen::Vector2d& rightPixel) const;

    calib::CameraModel left_, right_;
    calib::StereoExtrinsics stereo_;
};

}  // namespace rosa::stereo
