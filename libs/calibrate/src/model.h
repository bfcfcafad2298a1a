#pragma once
// Private: the projection model and a small Levenberg-Marquardt with numeric Jacobians,
// used for refinements and covariances (problems of a few hundred parameters at most).

#include "rosa/calib/calibration.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <functional>

namespace rosa::calibrate::detail {

// The distortion vector k1 k2 p1 p2 k3 as OpenCV takes it (1x5).
inline cv::Mat distortionMat(const calib::CameraModel& c) {
    return (cv::Mat_<double>(1, 5) << c.distortion[0], c.distortion[1], c.distortion[2],
            c.distortion[3], c.distortion[4]);
}

// Intrinsics as fx fy ox oy k1 k2 p1 p2 k3 (skew kept from the model, not estimated).
Eigen::Matrix<double, 9, 1> intrinsicVector(const calib::CameraModel& c);
calib::CameraModel withIntrinsics(calib::CameraModel c, const Eigen::Matrix<double, 9, 1>& v);

// Distorted pixel of a point in the camera frame (Bouguet/OpenCV model).
inline Eigen::Vector2d project(const calib::CameraModel& c, const Eigen::Vector3d& p) {
    const double x = p.x() / p.z(), y = p.y() / p.z();
    const double r2 = x * x + y * y;
    const auto& k = c.distortion;
    const double radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
    const double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y;
    return {c.fx * xd + c.skew * c.fx * yd + c.ox, c.fy * yd + c.oy};
}

Eigen::Isometry3d poseFrom(const Eigen::Matrix<double, 6, 1>& rt);  // Rodrigues + translation
Eigen::Matrix<double, 6, 1> poseVector(const Eigen::Isometry3d& pose);
Eigen::Isometry3d poseFromCv(const cv::Vec3d& rvec, const cv::Vec3d& tvec);

using Residuals = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

struct LsqResult {
    Eigen::VectorXd x;
    double rms = 0;              // RMS of the residuals
    Eigen::MatrixXd covariance;  // sigma^2 (J'J)^+, sigma^2 = SSE / (m - n)
};

// Minimises |f(x)|^2 from x0 (maxIterations 0: only evaluates the covariance at x0).
// `steps` are the numeric-differentiation steps per parameter.
LsqResult leastSquares(const Residuals& f, Eigen::VectorXd x0, const Eigen::VectorXd& steps,
                       int maxIterations);

}  // namespace rosa::calibrate::detail
