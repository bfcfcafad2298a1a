#pragma once
// Calibration of the lander's stereo head with OpenCV (thesis sections 6.1-6.3 and its
// future work; docs/calibration.md): each camera alone, the stereo pair with those
// intrinsics fixed, the board-to-left-camera transform at the PTU's initial orientation,
// and the camera's pose relative to the PTU axes from board views at many PTU angles.
// Every result carries its residuals and a covariance, from which predictLedError() tells
// the operator what the calibration is worth in millimetres at the rover's range.

#include "rosa/calib/calibration.h"
#include "rosa/calibrate/board.h"
#include "rosa/frames/frames.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace rosa::calibrate {

using Corners = std::vector<cv::Point2f>;

// One image's detection: `corners` empty when no board was found there.
struct Detected {
    std::string source;
    std::optional<Corners> corners;  // canonicalOrder()
    Detector detector = Detector::SectorBased;
    bool orientedByColour = false;
};
Detected detected(std::string source, const std::optional<BoardDetection>& detection);

// Reads and detects every image (8-bit grey or colour, converted); `imageSize` receives the
// size all must share (when it is already set, that of an earlier set, `sizeOrigin` names
// where it came from). Throws CalibrateError on an unreadable image or a size mismatch,
// naming both files.
std::vector<Detected> detectImages(const std::vector<std::string>& files, const BoardSpec& board,
                                   cv::Size& imageSize, const Progress& progress = {},
                                   std::string* sizeOrigin = nullptr);

// Makes every pair's numbering agree where the colours could not decide it (a symmetric
// board, or a dim image): a detection oriented by the image rule takes the orientation of
// its partner when the partner's came from the colours, else the right one turns to agree
// with the left one (their diagonals pointing the same way). Returns how many it turned.
size_t orientPairs(std::vector<Detected>& left, std::vector<Detected>& right);

// Pairs --left and --right lists by position; when their lengths differ, throws
// CalibrateError naming the files without a partner (matched on the part of the name that
// differs within each list, e.g. "07" of left07.jpg and right07.jpg).
void requireSamePairs(const std::vector<std::string>& left, const std::vector<std::string>& right);

// A view whose residual is far off the rest: above kOutlierFactor x the median of the
// views' residuals and above kOutlierFloorPx. Such views are left out and named (a
// misdetected board, a pair from two different moments, motion blur), unless kept.
inline constexpr double kOutlierFactor = 4.0;
inline constexpr double kOutlierFloorPx = 0.5;
struct FarOffView {
    std::string source;   // the image (for a pair: "LEFT + RIGHT")
    double rmsPx = 0;     // its residual in the fit with every view
    double medianPx = 0;  // the median it was compared with
    bool kept = false;    // keepOutliers: named but used
};
// Indices of the values far off the rest by the rule above.
std::vector<size_t> farOff(const std::vector<double>& rmsPx);

// Intrinsic parameter order of covariances: fx fy ox oy k1 k2 p1 p2 k3.
inline constexpr int kIntrinsicCount = 9;

struct MonoOptions {
    bool fixK3 = true;  // webcam lenses: k3 is noise (the thesis's kc(5) = 0)
    bool requireCoverage = true;
    size_t minViews = 10;
    bool keepOutliers = false;  // true: far-off views are named but kept
};

struct MonoResult {
    calib::CameraModel camera;
    double rmsPx = 0;
    std::vector<std::string> used;      // views used, in order
    std::vector<double> perViewRmsPx;   // same order
    std::vector<std::string> notFound;  // images with no board
    std::vector<FarOffView> farOff;     // far off the rest: left out unless kept
    // 1-sigma of fx fy ox oy k1 k2 p1 p2 k3 (OpenCV's stdDeviationsIntrinsics).
    std::array<double, kIntrinsicCount> sigma{};
    // Full covariance of the same nine (zero rows for fixed ones), from the Jacobian.
    Eigen::MatrixXd covariance;
    std::vector<Eigen::Isometry3d> boardToCamera;  // per used view
    nlohmann::json coverage;
};

MonoResult calibrateMono(const std::vector<Detected>& views, cv::Size imageSize,
                         const BoardSpec& board, const MonoOptions& options = {});

struct StereoOptions {
    // false (default): the thesis's lesson, each camera alone with full coverage, then the
    // extrinsics with those intrinsics fixed. true: stereoCalibrate refines all jointly.
    bool joint = false;
    MonoOptions mono;
    size_t minPairs = 8;
    bool keepOutliers = false;  // pairs far off the rest: named but kept
    // The quality gate (stereoQualityProblems()). It refuses by default: calibrateStereo
    // throws CalibrateError saying what is wrong and what to do.
    bool refuseImplausible = true;
    double maxStereoRmsPx = 1.0;
    double maxEpipolarPx = 1.0;
    // Largest relative disagreement between the fitted baseline and the median of the
    // baselines each pair's own board poses give.
    double maxBaselineDisagreement = 0.10;
    // > 0: the baseline measured on the head (unit of --square); refused beyond 5 % off.
    double expectedBaselineMm = 0;
};

// One pair of the stereo step: its reprojection RMS in each image after the fit.
struct PairResidual {
    std::string left, right;
    double leftRmsPx = 0, rightRmsPx = 0;
};

// Parameter order of the stereo covariance: left's nine intrinsics, right's nine, then the
// stereo rotation (Rodrigues vector, rad) and translation (mm) of X_right = R X_left + T.
inline constexpr int kStereoParamCount = 2 * kIntrinsicCount + 6;

struct StereoResult {
    MonoResult left, right;
    calib::StereoExtrinsics extrinsics;
    double stereoRmsPx = 0;
    double epipolarLeftPx = 0;   // mean distance of a left corner from its epipolar line
    double epipolarRightPx = 0;  // same in the right image
    double baselineMm = 0;
    size_t pairs = 0;
    std::vector<PairResidual> perPair;  // the pairs used, in order
    std::vector<FarOffView> farOff;     // pairs far off the rest: left out unless kept
    size_t reoriented = 0;              // orientPairs()'s count
    // The median of the baselines of each pair's own board poses (left and right mono).
    double perPairBaselineMedianMm = 0;
    // What the quality gate found wrong (empty: plausible); with refuseImplausible the
    // result is never returned with any.
    std::vector<std::string> problems;
    Eigen::MatrixXd covariance;  // kStereoParamCount square
};

// What is implausible about a stereo result under `options`' limits (each line says what
// is wrong); empty when nothing is.
std::vector<std::string> stereoQualityProblems(const StereoResult& result,
                                               const StereoOptions& options);

// `left[i]` and `right[i]` are the same moment's images.
StereoResult calibrateStereo(const std::vector<Detected>& left, const std::vector<Detected>& right,
                             cv::Size imageSize, const BoardSpec& board,
                             const StereoOptions& options = {});

// Table 4: P_c = R1 P_w + T1 from one view of the board at the PTU's initial orientation.
struct WorldResult {
    Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity();
    Eigen::Vector3d T1 = Eigen::Vector3d::Zero();
    double rmsPx = 0;
};
WorldResult calibrateWorld(const Corners& corners, const BoardSpec& board,
                           const calib::CameraModel& left);

// One board view at known PTU angles (either camera may have missed the board).
struct PtuView {
    std::string source;
    frames::PtuAngles angles;
    std::optional<Corners> left, right;
};

struct PointAgreement {
    double maxPairMm = 0;  // largest distance between two views' positions of the point
    double rmsMm = 0;      // RMS distance from their mean
};

struct PtuResult {
    // The calibrated chain: T2 and T3 as given, R1 and T1 chosen so that the mount
    // P_c = R1 (P_p + T2) + T1 is the calibrated camera pose relative to the PTU axes.
    calib::LanderChain chain;
    Eigen::Isometry3d ptuToLeftCamera = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d boardToBase = Eigen::Isometry3d::Identity();
    Eigen::Vector3d cameraCentreInPtuBefore = Eigen::Vector3d::Zero();
    Eigen::Vector3d cameraCentreInPtuAfter = Eigen::Vector3d::Zero();
    double rmsBeforePx = 0, rmsAfterPx = 0;
    std::vector<std::string> used;
    std::vector<double> perViewRmsPx;
    std::vector<std::string> notFound;
    // The board's centre located in every view, mapped to the base frame.
    PointAgreement before, after;
    bool handEyeInitialised = false;  // false: started from the given chain instead
    Eigen::MatrixXd covariance;       // 6 x 6: mount rotation (rad) then translation (mm)
};

struct PtuOptions {
    size_t minViews = 6;
    double minPanSpanDeg = 10;
    double minTiltSpanDeg = 10;
};

PtuResult calibratePtu(const std::vector<PtuView>& views, const BoardSpec& board,
                       const calib::Calibration& calibration, const PtuOptions& options = {});

// Where the board's centre lands in the base frame for one view, through `chain`.
Eigen::Vector3d boardCentreInBase(const PtuView& view, const BoardSpec& board,
                                  const calib::Calibration& calibration,
                                  const calib::LanderChain& chain);
PointAgreement pointAgreement(const std::vector<Eigen::Vector3d>& positions);

// Predicted 1-sigma position error (mm, RMS over the three axes) of an LED localized by
// stereo at each range, straight ahead of the stereo head, from the calibration's
// covariance: `stereoCovariance` (kStereoParamCount square) and optionally the PTU mount's
// (6 x 6, error then in the base frame). Linear propagation through the triangulation.
struct ErrorAtRange {
    double rangeMm = 0;
    double predictedMm = 0;
};
std::vector<ErrorAtRange> predictLedError(const calib::Calibration& calibration,
                                          const Eigen::MatrixXd& stereoCovariance,
                                          const Eigen::MatrixXd& mountCovariance = {},
                                          const std::vector<double>& rangesMm = {
                                              1000, 2000, 3000, 5000, 7000, 10000, 13000});

// The calibration with the stereo parameters moved by `delta` (kStereoParamCount).
calib::Calibration perturbStereo(const calib::Calibration& calibration,
                                 const Eigen::VectorXd& delta);

// A ROS camera_info YAML (sensor_msgs/CameraInfo, plumb_bob). For a stereo pair pass the
// rectification and projection from rectifyStereo(); for one camera R = I, P = [K 0].
std::string cameraInfoYaml(const std::string& cameraName, const calib::CameraModel& camera,
                           const Eigen::Matrix3d& rectification = Eigen::Matrix3d::Identity(),
                           const Eigen::Matrix<double, 3, 4>* projection = nullptr);
struct Rectification {
    Eigen::Matrix3d leftR, rightR;
    Eigen::Matrix<double, 3, 4> leftP, rightP;
};
Rectification rectifyStereo(const calib::Calibration& calibration);

// A standalone camera file ("rosa-camera/1"): the camera keys of docs/calibration-format.md
// plus the RMS and 1-sigma uncertainties.
std::string cameraYaml(const MonoResult& result);

// Optional section `calibration_report` appended to a rosa-calibration/1 file (the loader
// ignores it): residuals, the stereo covariance and the predicted error against range.
std::string reportYaml(const nlohmann::json& report, const Eigen::MatrixXd& stereoCovariance);
// Reads the stereo covariance from a file's calibration_report, if it has one.
std::optional<Eigen::MatrixXd> readStereoCovariance(const std::string& file);

nlohmann::json toJson(const std::vector<ErrorAtRange>& errors);

}  // namespace rosa::calibrate
