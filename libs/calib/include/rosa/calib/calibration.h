#pragma once
// The calibration of the lander's stereo head: both cameras' intrinsics and lens
// distortion, the stereo extrinsics, and the chain that ties the left camera to the PTU
// and to the base frame on the ground. Lengths are millimetres, angles degrees.
// The file format (OpenCV FileStorage YAML) is documented in docs/calibration-format.md.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace rosa::calib {

// A load or validation failure; the message names the file, the key and the problem.
class CalibrationError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Pinhole camera with Bouguet/OpenCV distortion (k1, k2, p1, p2, k3). skew is the
// thesis's alpha_c: K(0,1) = skew * fx (eq. 4.3).
struct CameraModel {
    cv::Size imageSize{640, 480};
    double fx = 0, fy = 0, ox = 0, oy = 0, skew = 0;
    std::array<double, 5> distortion{0, 0, 0, 0, 0};

    cv::Matx33d cameraMatrix() const;
    // Pixel of a point in this camera's frame (Z > 0), lens distortion applied.
    Eigen::Vector2d project(const Eigen::Vector3d& pointCamera) const;
    // Pixel of a point ignoring the distortion (the thesis's model).
    Eigen::Vector2d projectIdeal(const Eigen::Vector3d& pointCamera) const;
    // Distorted pixel -> undistorted normalized image coordinates (x/z, y/z), by
    // cv::undistortPoints iterated to convergence.
    Eigen::Vector2d undistortToNormalized(const Eigen::Vector2d& pixel) const;
    // Normalized undistorted coordinates -> distorted pixel.
    Eigen::Vector2d normalizedToPixel(const Eigen::Vector2d& normalized) const;
    // The undistorted normalized ray (x/z, y/z) of every pixel centre, CV_64FC2 of
    // imageSize: what a renderer traces the scene along.
    cv::Mat pixelRays() const;
};

// X_right = R * X_left + T.
struct StereoExtrinsics {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d T = Eigen::Vector3d::Zero();
};

// Section 4.3 with the seed's errata resolved:
//   P_c = R1 * P_w + T1   (world/chessboard -> initial left camera, Table 4)
//   P_w = P_p + T2        (PTU initial frame -> world, eq. 4.24)
//   P_p = P_b + T3        (base frame -> PTU initial frame, eq. 4.26)
//   P_init = Rz(panSign * pan) * Ry(tilt) * P_moved   (eq. 4.19)
struct LanderChain {
    Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity();
    Eigen::Vector3d T1 = Eigen::Vector3d::Zero();
    Eigen::Vector3d T2 = Eigen::Vector3d::Zero();
    Eigen::Vector3d T3 = Eigen::Vector3d::Zero();
    // +1: the thesis's model (positive pan turns the head counter-clockwise seen from
    // above). -1 for a PTU whose pan counts the other way.
    double panSign = 1.0;
};

struct Calibration {
    std::string name;
    CameraModel left, right;
    StereoExtrinsics stereo;
    LanderChain lander;
};

// Largest deviation of a singular value of a rotation-like matrix from 1 accepted on load.
// Table 4's R1 (printed to four decimals) deviates by 0.4 %; beyond 1 % it is not a rotation.
inline constexpr double kRotationTolerance = 0.01;

// Range of the lengths of the file (mm). ROSA works within 15 m of its lander, so every
// offset of the chain (lander.T1: the world board from the camera; T2: the board from the
// PTU rotation centre; T3: the rotation centre from the mast's foot) and the left camera's
// distance from the base frame through the whole chain (the total, bounded as well as each
// part) are at most kMaxChainOffsetMm: a part beyond the working radius is a typo or an
// attack (issue 22: [0, 0, 1e9] gave 896 km fixes), not a lander. The stereo baseline
// (stereo.T) is a bar on the lander's PTU: 1 mm to kMaxBaselineMm (the thesis's is 400).
inline constexpr double kMaxChainOffsetMm = 15000;
inline constexpr double kMaxBaselineMm = 2000;
// Image sides (the capture format's limit, docs/capture-format.md) and focal lengths: a
// focal length beyond 100 image widths (a field of view under 0.6 deg) is no camera here.
inline constexpr int kMaxImageSide = 8192;
inline constexpr double kMaxFocalInWidths = 100;

// Nearest rotation matrix in the Frobenius norm (SVD: U * diag(1, 1, det) * V^T).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& m);
// max |sigma_i - 1| of m's singular values; +inf if det(m) <= 0.
double rotationDeviation(const Eigen::Matrix3d& m);

// Input bounds (docs/threat-model.md): the file is a regular file of at most
// rosa::kMaxCalibrationBytes (1 MiB); the YAML nests at most this deep (blocks, sequence
// dashes and flow brackets counted together), so the recursive parser cannot run out of
// stack.
inline constexpr std::size_t kMaxCalibrationNesting = 16;

// The file's integers: OpenCV's parser narrows an integer to 32 bits (2^32 + 640 reads as
// 640) and reads a leading 0 as octal (0640 as 416), silently. Every integer literal of the
// text is checked before it is parsed: decimal, no leading zero, within 32 bits; else
// CalibrationError naming the line and the literal.
void checkIntegerLiterals(const std::string& yamlText, const std::string& origin);

// Reads and validates a calibration file. Rotations within kRotationTolerance are replaced
// by their nearest rotation (logged when the change exceeds 1e-6). Throws CalibrationError.
Calibration loadCalibration(const std::filesystem::path& file);
// Same, from the file's text; `origin` names it in errors.
Calibration parseCalibration(const std::string& yamlText, const std::string& origin);
// Validates without loading (every check loadCalibration does). Throws CalibrationError.
void validate(const Calibration& calibration);
// Writes the calibration atomically (refuses to overwrite an existing file).
void saveCalibration(const std::filesystem::path& file, const Calibration& calibration);
std::string toYaml(const Calibration& calibration);

}  // namespace rosa::calib
