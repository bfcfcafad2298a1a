#include "rosa/stereo/triangulate.h"

#include <Eigen/Dense>

#include <cmath>

namespace rosa::stereo {

const char* toString(Method method) {
    switch (method) {
        case Method::Thesis:
            return "thesis";
        case Method::Undistorted:
            return "undistorted";
        case Method::Refined:
            return "refined";
    }
    return "?";
}

Eigen::Vector3d linearLeastSquares(const calib::CameraModel& l, const calib::CameraModel& r,
                                   const calib::StereoExtrinsics& s, const Eigen::Vector2d& pl,
                                   const Eigen::Vector2d& pr) {
    // From x - ox = fx X/Z + skew fx Y/Z and y - oy = fy Y/Z for each camera, the right
    // camera's point being R X + T. Multiplying out gives two linear rows per camera.
    Eigen::Matrix<double, 4, 3> a;
    Eigen::Vector4d b;
    a.row(0) << l.fx, l.skew * l.fx, l.ox - pl.x();
    a.row(1) << 0, l.fy, l.oy - pl.y();
    b(0) = 0;
    b(1) = 0;
    const Eigen::RowVector3d r1 = s.R.row(0), r2 = s.R.row(1), r3 = s.R.row(2);
    const double ex = r.ox - pr.x(), ey = r.oy - pr.y();
    a.row(2) = r.fx * r1 + r.skew * r.fx * r2 + ex * r3;
    a.row(3) = r.fy * r2 + ey * r3;
    b(2) = -(r.fx * s.T.x() + r.skew * r.fx * s.T.y() + ex * s.T.z());
    b(3) = -(r.fy * s.T.y() + ey * s.T.z());
    return a.colPivHouseholderQr().solve(b);
}

Triangulator::Triangulator(const calib::Calibration& c)
    : left_(c.left), right_(c.right), stereo_(c.stereo) {}

Eigen::Vector2d Triangulator::projectLeft(const Eigen::Vector3d& x) const {
    return left_.project(x);
}

Eigen::Vector2d Triangulator::projectRight(const Eigen::Vector3d& x) const {
    return right_.project(stereo_.R * x + stereo_.T);
}

double Triangulator::residualPx(const Eigen::Vector3d& x, const Eigen::Vector2d& pl,
                                const Eigen::Vector2d& pr) const {
    const double sum = (projectLeft(x) - pl).squaredNorm() + (projectRight(x) - pr).squaredNorm();
    return std::sqrt(sum / 2);
}

Eigen::Vector2d Triangulator::idealLeft(const Eigen::Vector2d& pixel) const {
    const Eigen::Vector2d n = left_.undistortToNormalized(pixel);
    return left_.projectIdeal({n.x(), n.y(), 1.0});
}

Eigen::Vector2d Triangulator::idealRight(const Eigen::Vector2d& pixel) const {
    const Eigen::Vector2d n = right_.undistortToNormalized(pixel);
    return right_.projectIdeal({n.x(), n.y(), 1.0});
}

Eigen::Vector3d Triangulator::refine(Eigen::Vector3d x, const Eigen::Vector2d& pl,
                                     const Eigen::Vector2d& pr) const {
    // Gauss-Newton on the four reprojection residuals; the linear solution is already
    // within a fraction of a pixel, so a few steps converge.
    auto residuals = [&](const Eigen::Vector3d& p) {
        Eigen::Vector4d e;
        e.head<2>() = projectLeft(p) - pl;
        e.tail<2>() = projectRight(p) - pr;
        return e;
    };
    for (int iteration = 0; iteration < 10; ++iteration) {
        const Eigen::Vector4d e = residuals(x);
        Eigen::Matrix<double, 4, 3> j;
        for (int k = 0; k < 3; ++k) {
            const double h = 1e-6 * std::max(1.0, x.norm());
            Eigen::Vector3d step = Eigen::Vector3d::Zero();
            step(k) = h;
            j.col(k) = (residuals(x + step) - residuals(x - step)) / (2 * h);
        }
        const Eigen::Vector3d delta = j.colPivHouseholderQr().solve(-e);
        x += delta;
        if (delta.norm() < 1e-9 * std::max(1.0, x.norm())) {
            break;
        }
    }
    return x;
}

StereoPoint Triangulator::triangulate(const Eigen::Vector2d& pl, const Eigen::Vector2d& pr,
                                      Method method) const {
    StereoPoint p;
    if (method == Method::Thesis) {
        p.leftCamera = linearLeastSquares(left_, right_, stereo_, pl, pr);
    } else {
        p.leftCamera = linearLeastSquares(left_, right_, stereo_, idealLeft(pl), idealRight(pr));
        if (method == Method::Refined) {
            p.leftCamera = refine(p.leftCamera, pl, pr);
        }
    }
    p.residualPx = residualPx(p.leftCamera, pl, pr);
    return p;
}

}  // namespace rosa::stereo
