#include "model.h"

#include <opencv2/calib3d.hpp>

#include <cmath>

namespace rosa::calibrate::detail {

Eigen::Matrix<double, 9, 1> intrinsicVector(const calib::CameraModel& c) {
    Eigen::Matrix<double, 9, 1> v;
    v << c.fx, c.fy, c.ox, c.oy, c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3],
        c.distortion[4];
    return v;
}

calib::CameraModel withIntrinsics(calib::CameraModel c, const Eigen::Matrix<double, 9, 1>& v) {
    c.fx = v[0];
    c.fy = v[1];
    c.ox = v[2];
    c.oy = v[3];
    for (int i = 0; i < 5; ++i) {
        c.distortion[static_cast<size_t>(i)] = v[4 + i];
    }
    return c;
}

Eigen::Isometry3d poseFrom(const Eigen::Matrix<double, 6, 1>& rt) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d r = rt.head<3>();
    const double angle = r.norm();
    if (angle > 1e-15) {
        pose.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
    }
    pose.translation() = rt.tail<3>();
    return pose;
}

Eigen::Matrix<double, 6, 1> poseVector(const Eigen::Isometry3d& pose) {
    const Eigen::AngleAxisd aa(pose.linear());
    Eigen::Matrix<double, 6, 1> v;
    v.head<3>() = aa.axis() * aa.angle();
    v.tail<3>() = pose.translation();
    return v;
}

Eigen::Isometry3d poseFromCv(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
    Eigen::Matrix<double, 6, 1> v;
    v << rvec[0], rvec[1], rvec[2], tvec[0], tvec[1], tvec[2];
    return poseFrom(v);
}

namespace {

Eigen::MatrixXd jacobian(const Residuals& f, const Eigen::VectorXd& x, const Eigen::VectorXd& steps,
                         Eigen::Index m) {
    Eigen::MatrixXd j(m, x.size());
    Eigen::VectorXd probe = x;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        if (steps[i] == 0) {
            j.col(i).setZero();  // a fixed parameter
            continue;
        }
        probe[i] = x[i] + steps[i];
        const Eigen::VectorXd plus = f(probe);
        probe[i] = x[i] - steps[i];
        const Eigen::VectorXd minus = f(probe);
        probe[i] = x[i];
        j.col(i) = (plus - minus) / (2 * steps[i]);
    }
    return j;
}

}  // namespace

LsqResult leastSquares(const Residuals& f, Eigen::VectorXd x, const Eigen::VectorXd& steps,
                       int maxIterations) {
    Eigen::VectorXd r = f(x);
    const Eigen::Index m = r.size();
    double cost = r.squaredNorm();
    double lambda = 1e-3;
    Eigen::MatrixXd j = jacobian(f, x, steps, m);
    for (int it = 0; it < maxIterations; ++it) {
        const Eigen::MatrixXd jtj = j.transpose() * j;
        const Eigen::VectorXd g = j.transpose() * r;
        bool improved = false;
        for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
            Eigen::MatrixXd a = jtj;
            for (Eigen::Index i = 0; i < a.rows(); ++i) {
                a(i, i) += lambda * std::max(jtj(i, i), 1e-12) + (steps[i] == 0 ? 1.0 : 0.0);
            }
            const Eigen::VectorXd dx = -a.ldlt().solve(g);
            const Eigen::VectorXd candidate = x + dx;
            const Eigen::VectorXd rc = f(candidate);
            const double cc = rc.squaredNorm();
            if (std::isfinite(cc) && cc < cost) {
                const double gain = (cost - cc) / std::max(cost, 1e-300);
                x = candidate;
                r = rc;
                cost = cc;
                lambda = std::max(lambda / 3, 1e-9);
                improved = true;
                if (gain < 1e-10) {
                    it = maxIterations;
                }
            } else {
                lambda *= 4;
            }
        }
        if (!improved) {
            break;
        }
        j = jacobian(f, x, steps, m);
    }
    LsqResult out;
    out.x = x;
    out.rms = std::sqrt(cost / static_cast<double>(m));
    Eigen::Index free = 0;
    for (Eigen::Index i = 0; i < steps.size(); ++i) {
        free += steps[i] != 0 ? 1 : 0;
    }
    const double dof = std::max<double>(1.0, static_cast<double>(m - free));
    const double sigma2 = cost / dof;
    const Eigen::MatrixXd jtj = j.transpose() * j;
    out.covariance = sigma2 * jtj.completeOrthogonalDecomposition().pseudoInverse();
    return out;
}

}  // namespace rosa::calibrate::detail
