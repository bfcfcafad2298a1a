#include "rosa/calibrate/calibrate.h"

#include "model.h"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace rosa::calibrate {

calib::Calibration perturbStereo(const calib::Calibration& c, const Eigen::VectorXd& delta) {
    calib::Calibration out = c;
    out.left = detail::withIntrinsics(
        c.left, detail::intrinsicVector(c.left) + delta.segment<kIntrinsicCount>(0));
    out.right =
        detail::withIntrinsics(c.right, detail::intrinsicVector(c.right) +
                                            delta.segment<kIntrinsicCount>(kIntrinsicCount));
    Eigen::Isometry3d l2r = Eigen::Isometry3d::Identity();
    l2r.linear() = c.stereo.R;
    l2r.translation() = c.stereo.T;
    const Eigen::Isometry3d moved =
        detail::poseFrom(detail::poseVector(l2r) + delta.segment<6>(2 * kIntrinsicCount));
    out.stereo.R = moved.linear();
    out.stereo.T = moved.translation();
    return out;
}

namespace {

// The four image coordinates of a left-camera point (left u v, right u v).
Eigen::Vector4d pixels(const calib::Calibration& c, const Eigen::Vector3d& left) {
    const Eigen::Vector3d right = c.stereo.R * left + c.stereo.T;
    Eigen::Vector4d out;
    out << detail::project(c.left, left), detail::project(c.right, right);
    return out;
}

}  // namespace

std::vector<ErrorAtRange> predictLedError(const calib::Calibration& calibration,
                                          const Eigen::MatrixXd& stereoCovariance,
                                          const Eigen::MatrixXd& mountCovariance,
                                          const std::vector<double>& rangesMm) {
    if (stereoCovariance.rows() != kStereoParamCount ||
        stereoCovariance.cols() != kStereoParamCount) {
        throw CalibrateError("predictLedError: the stereo covariance must be 24 x 24");
    }
    const bool withMount = mountCovariance.size() > 0;
    // Straight ahead of the head: from the midpoint of the camera centres along the left
    // camera's optical axis.
    const Eigen::Vector3d rightCentre = -calibration.stereo.R.transpose() * calibration.stereo.T;
    const Eigen::Vector3d mid = rightCentre / 2;
    const Eigen::Vector3d steps3(1e-3, 1e-3, 1e-3);
    Eigen::Matrix<double, kStereoParamCount, 1> pSteps;
    pSteps << 1e-3, 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-7, 1e-7, 1e-6, 1e-3, 1e-3, 1e-3, 1e-3, 1e-6,
        1e-6, 1e-7, 1e-7, 1e-6, 1e-7, 1e-7, 1e-7, 1e-4, 1e-4, 1e-4;
    std::vector<ErrorAtRange> out;
    for (double range : rangesMm) {
        const Eigen::Vector3d x = mid + Eigen::Vector3d(0, 0, range);
        // A calibration off by dp triangulates the pixels the true one sees at
        // J_x dX + J_p dp = 0 (least squares): dX = -(J_x' J_x)^-1 J_x' J_p dp.
        Eigen::Matrix<double, 4, 3> jx;
        for (int i = 0; i < 3; ++i) {
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            d[i] = steps3[i];
            jx.col(i) = (pixels(calibration, x + d) - pixels(calibration, x - d)) / (2 * steps3[i]);
        }
        Eigen::Matrix<double, 4, kStereoParamCount> jp;
        for (int i = 0; i < kStereoParamCount; ++i) {
            Eigen::VectorXd d = Eigen::VectorXd::Zero(kStereoParamCount);
            d[i] = pSteps[i];
            jp.col(i) = (pixels(perturbStereo(calibration, d), x) -
                         pixels(perturbStereo(calibration, -d), x)) /
                        (2 * pSteps[i]);
        }
        const Eigen::Matrix<double, 3, 4> solve = (jx.transpose() * jx).inverse() * jx.transpose();
        const Eigen::Matrix<double, 3, kStereoParamCount> jPoint = -solve * jp;
        Eigen::Matrix3d cov = jPoint * stereoCovariance * jPoint.transpose();
        if (withMount) {
            // The point in the base frame at pan 0, tilt 0 moves with the mount too.
            const Eigen::Isometry3d mount =
                frames::LanderFrames(calibration.lander).ptuToLeftCamera();
            const Eigen::Matrix<double, 6, 1> m0 = detail::poseVector(mount);
            Eigen::Matrix<double, 3, 6> jm;
            for (int i = 0; i < 6; ++i) {
                Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
                d[i] = i < 3 ? 1e-7 : 1e-4;
                jm.col(i) = (detail::poseFrom(m0 + d).inverse() * x -
                             detail::poseFrom(m0 - d).inverse() * x) /
                            (2 * d[i]);
            }
            const Eigen::Matrix3d r = mount.linear().transpose();
            cov = r * cov * r.transpose() + jm * mountCovariance * jm.transpose();
        }
        out.push_back({range, std::sqrt(std::max(0.0, cov.trace()))});
    }
    return out;
}

nlohmann::json toJson(const std::vector<ErrorAtRange>& errors) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : errors) {
        a.push_back({{"range_mm", e.rangeMm}, {"predicted_error_mm", e.predictedMm}});
    }
    return a;
}

namespace {

void writeMatrix(std::ostringstream& out, const std::string& name, int rows, int cols,
                 const double* rowMajor) {
    out << "   " << name << ": {rows: " << rows << ", cols: " << cols << ", data: [";
    for (int i = 0; i < rows * cols; ++i) {
        out << (i ? ", " : "") << rowMajor[i];
    }
    out << "]}\n";
}

}  // namespace

std::string cameraInfoYaml(const std::string& cameraName, const calib::CameraModel& c,
                           const Eigen::Matrix3d& rectification,
                           const Eigen::Matrix<double, 3, 4>* projection) {
    std::ostringstream out;
    out << std::setprecision(12);
    out << "image_width: " << c.imageSize.width << "\nimage_height: " << c.imageSize.height
        << "\ncamera_name: " << cameraName << "\n";
    const double k[9] = {c.fx, c.skew * c.fx, c.ox, 0, c.fy, c.oy, 0, 0, 1};
    const auto block = [&](const std::string& name, int rows, int cols, const double* data) {
        out << name << ":\n  rows: " << rows << "\n  cols: " << cols << "\n  data: [";
        for (int i = 0; i < rows * cols; ++i) {
            out << (i ? ", " : "") << data[i];
        }
        out << "]\n";
    };
    block("camera_matrix", 3, 3, k);
    out << "distortion_model: plumb_bob\n";
    block("distortion_coefficients", 1, 5, c.distortion.data());
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r = rectification;
    block("rectification_matrix", 3, 3, r.data());
    Eigen::Matrix<double, 3, 4, Eigen::RowMajor> p;
    if (projection) {
        p = *projection;
    } else {
        p.setZero();
        p.block<3, 3>(0, 0) = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k);
    }
    block("projection_matrix", 3, 4, p.data());
    return out.str();
}

Rectification rectifyStereo(const calib::Calibration& c) {
    const auto k = [](const calib::CameraModel& m) {
        return cv::Matx33d(m.fx, m.skew * m.fx, m.ox, 0, m.fy, m.oy, 0, 0, 1);
    };
    const auto d = [](const calib::CameraModel& m) {
        return cv::Vec<double, 5>(m.distortion[0], m.distortion[1], m.distortion[2],
                                  m.distortion[3], m.distortion[4]);
    };
    cv::Matx33d r;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            r(i, j) = c.stereo.R(i, j);
        }
    }
    // ROS counts the projection's Tx in metres: the file's millimetres / 1000.
    const cv::Vec3d t(c.stereo.T.x() / 1000, c.stereo.T.y() / 1000, c.stereo.T.z() / 1000);
    cv::Mat r1, r2, p1, p2, q;
    cv::stereoRectify(k(c.left), d(c.left), k(c.right), d(c.right), c.left.imageSize, r, t, r1, r2,
                      p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0);
    Rectification out;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            out.leftR(i, j) = r1.at<double>(i, j);
            out.rightR(i, j) = r2.at<double>(i, j);
        }
        for (int j = 0; j < 4; ++j) {
            out.leftP(i, j) = p1.at<double>(i, j);
            out.rightP(i, j) = p2.at<double>(i, j);
        }
    }
    return out;
}

std::string cameraYaml(const MonoResult& m) {
    std::ostringstream out;
    out << std::setprecision(17);
    const auto& c = m.camera;
    out << "%YAML:1.0\n---\nformat: \"rosa-camera/1\"\n"
        << "image_width: " << c.imageSize.width << "\nimage_height: " << c.imageSize.height
        << "\nfx: " << c.fx << "\nfy: " << c.fy << "\nox: " << c.ox << "\noy: " << c.oy
        << "\nskew: " << c.skew << "\ndistortion: [";
    for (size_t i = 0; i < 5; ++i) {
        out << (i ? ", " : " ") << c.distortion[i];
    }
    out << " ]\nrms_px: " << m.rmsPx << "\nviews: " << m.used.size() << "\n";
    out << "sigma: {fx: " << m.sigma[0] << ", fy: " << m.sigma[1] << ", ox: " << m.sigma[2]
        << ", oy: " << m.sigma[3] << ", k1: " << m.sigma[4] << ", k2: " << m.sigma[5]
        << ", p1: " << m.sigma[6] << ", p2: " << m.sigma[7] << ", k3: " << m.sigma[8] << "}\n";
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov = m.covariance;
    writeMatrix(out, "covariance", static_cast<int>(cov.rows()), static_cast<int>(cov.cols()),
                cov.data());
    return out.str();
}

std::string reportYaml(const nlohmann::json& report, const Eigen::MatrixXd& stereoCovariance) {
    std::ostringstream out;
    out << std::setprecision(17);
    out << "# Written by rosa calibrate; the localizer ignores this section "
           "(docs/calibration-format.md).\ncalibration_report:\n";
    for (const auto& [key, value] : report.items()) {
        if (value.is_number()) {
            out << "   " << key << ": " << value.get<double>() << "\n";
        } else if (value.is_string()) {
            out << "   " << key << ": " << nlohmann::json(value.get<std::string>()).dump() << "\n";
        }
    }
    if (report.contains("predicted_error")) {
        out << "   predicted_error_mm: [";
        bool first = true;
        for (const auto& e : report["predicted_error"]) {
            out << (first ? " " : ", ") << e["range_mm"].get<double>() << ", "
                << e["predicted_error_mm"].get<double>();
            first = false;
        }
        out << " ]\n";
    }
    if (stereoCovariance.size() > 0) {
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov =
            stereoCovariance;
        writeMatrix(out, "stereo_covariance", static_cast<int>(cov.rows()),
                    static_cast<int>(cov.cols()), cov.data());
    }
    return out.str();
}

std::optional<Eigen::MatrixXd> readStereoCovariance(const std::string& file) {
    cv::FileStorage fs(file, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
        return std::nullopt;
    }
    const cv::FileNode node = fs["calibration_report"]["stereo_covariance"];
    if (node.empty() || !node.isMap()) {
        return std::nullopt;
    }
    const int rows = static_cast<int>(node["rows"]), cols = static_cast<int>(node["cols"]);
    std::vector<double> data;
    node["data"] >> data;
    if (rows != kStereoParamCount || cols != kStereoParamCount ||
        data.size() != static_cast<size_t>(rows * cols)) {
        throw CalibrateError(file + ": calibration_report.stereo_covariance must be 24 x 24");
    }
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
            m(i, j) = data[static_cast<size_t>(i * cols + j)];
        }
    }
    return m;
}

}  // namespace rosa::calibrate
