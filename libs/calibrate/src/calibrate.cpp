#include "rosa/calibrate/calibrate.h"

#include "model.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <sstream>

namespace rosa::calibrate {

using detail::poseFromCv;

std::vector<Detected> detectImages(const std::vector<std::string>& files, const BoardSpec& board,
                                   cv::Size& imageSize, const Progress& progress) {
    std::vector<Detected> out;
    for (size_t i = 0; i < files.size(); ++i) {
        const cv::Mat grey = cv::imread(files[i], cv::IMREAD_GRAYSCALE);
        if (grey.empty()) {
            throw CalibrateError(files[i] + ": not a readable image");
        }
        if (imageSize.area() == 0) {
            imageSize = grey.size();
        } else if (grey.size() != imageSize) {
            throw CalibrateError(files[i] + ": " + std::to_string(grey.cols) + "x" +
                                 std::to_string(grey.rows) + " differs from the other images' " +
                                 std::to_string(imageSize.width) + "x" +
                                 std::to_string(imageSize.height));
        }
        out.push_back({files[i], detectBoard(grey, board)});
        if (progress) {
            progress(i + 1, files.size());
        }
    }
    return out;
}

namespace {

calib::CameraModel cameraFrom(const cv::Mat& k, const cv::Mat& d, cv::Size size) {
    calib::CameraModel c;
    c.imageSize = size;
    c.fx = k.at<double>(0, 0);
    c.fy = k.at<double>(1, 1);
    c.ox = k.at<double>(0, 2);
    c.oy = k.at<double>(1, 2);
    c.skew = 0;
    for (int i = 0; i < 5; ++i) {
        c.distortion[static_cast<size_t>(i)] = d.at<double>(i);
    }
    return c;
}

std::vector<Eigen::Vector3d> boardPointsEigen(const BoardSpec& board) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : boardPoints(board)) {
        out.emplace_back(p.x, p.y, p.z);
    }
    return out;
}

Eigen::VectorXd intrinsicSteps(bool fixK3) {
    Eigen::VectorXd s(kIntrinsicCount);
    s << 1e-3, 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-7, 1e-7, fixK3 ? 0.0 : 1e-6;
    return s;
}

void appendPoseSteps(Eigen::VectorXd& steps, Eigen::Index at) {
    steps.segment(at, 3).setConstant(1e-7);
    steps.segment(at + 3, 3).setConstant(1e-4);
}

std::string listOf(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) {
        out += "\n  " + n;
    }
    return out;
}

// One camera's observations for the covariance problem.
struct Observation {
    int camera;       // 0 left, 1 right
    int pose;         // index of the board pose parameter block
    bool poseInLeft;  // the pose is board->left and the right camera sees it through stereo
    const Corners* corners;
};

}  // namespace

MonoResult calibrateMono(const std::vector<Detected>& views, cv::Size imageSize,
                         const BoardSpec& board, const MonoOptions& options) {
    MonoResult result;
    std::vector<std::vector<cv::Point3f>> objects;
    std::vector<Corners> images;
    Coverage coverage(imageSize, board);
    for (const auto& v : views) {
        if (!v.corners) {
            result.notFound.push_back(v.source);
            continue;
        }
        result.used.push_back(v.source);
        objects.push_back(boardPoints(board));
        images.push_back(*v.corners);
        coverage.add(*v.corners);
    }
    result.coverage = coverage.toJson(options.minViews);
    const auto missing = coverage.missing(options.minViews);
    const bool tooFew = images.size() < std::max<size_t>(options.minViews, 3);
    if (tooFew || (options.requireCoverage && !missing.empty())) {
        std::string message = "not enough for a calibration (" + std::to_string(images.size()) +
                              " view(s) with the board found):" + listOf(missing);
        if (!result.notFound.empty()) {
            message += "\nno board found in:" + listOf(result.notFound);
        }
        throw CalibrateError(message);
    }

    cv::Mat k, d, stdIntrinsics, stdExtrinsics, perView;
    std::vector<cv::Mat> rvecs, tvecs;
    const int flags = options.fixK3 ? cv::CALIB_FIX_K3 : 0;
    result.rmsPx = cv::calibrateCamera(
        objects, images, imageSize, k, d, rvecs, tvecs, stdIntrinsics, stdExtrinsics, perView,
        flags, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    result.camera = cameraFrom(k, d, imageSize);
    // stdDeviationsIntrinsics: fx fy cx cy k1 k2 p1 p2 k3 ...
    for (int i = 0; i < kIntrinsicCount; ++i) {
        result.sigma[static_cast<size_t>(i)] = stdIntrinsics.at<double>(i);
    }
    for (int i = 0; i < perView.rows; ++i) {
        result.perViewRmsPx.push_back(perView.at<double>(i));
    }
    for (size_t i = 0; i < rvecs.size(); ++i) {
        result.boardToCamera.push_back(poseFromCv(rvecs[i], tvecs[i]));
    }

    // The full covariance (OpenCV gives only the diagonal): intrinsics and every view's pose.
    const auto points = boardPointsEigen(board);
    const Eigen::Index n = kIntrinsicCount + 6 * static_cast<Eigen::Index>(images.size());
    Eigen::VectorXd x(n), steps(n);
    x.head<kIntrinsicCount>() = detail::intrinsicVector(result.camera);
    steps.head(kIntrinsicCount) = intrinsicSteps(options.fixK3);
    for (size_t v = 0; v < images.size(); ++v) {
        const Eigen::Index at = kIntrinsicCount + 6 * static_cast<Eigen::Index>(v);
        x.segment<6>(at) = detail::poseVector(result.boardToCamera[v]);
        appendPoseSteps(steps, at);
    }
    const calib::CameraModel base = result.camera;
    const auto residuals = [&](const Eigen::VectorXd& p) {
        const calib::CameraModel c = detail::withIntrinsics(base, p.head<kIntrinsicCount>());
        Eigen::VectorXd r(static_cast<Eigen::Index>(images.size() * points.size() * 2));
        Eigen::Index at = 0;
        for (size_t v = 0; v < images.size(); ++v) {
            const Eigen::Isometry3d pose =
                detail::poseFrom(p.segment<6>(kIntrinsicCount + 6 * static_cast<Eigen::Index>(v)));
            for (size_t i = 0; i < points.size(); ++i) {
                const Eigen::Vector2d px = detail::project(c, pose * points[i]);
                r[at++] = px.x() - images[v][i].x;
                r[at++] = px.y() - images[v][i].y;
            }
        }
        return r;
    };
    const auto lsq = detail::leastSquares(residuals, x, steps, 0);
    result.covariance = lsq.covariance.topLeftCorner(kIntrinsicCount, kIntrinsicCount);
    return result;
}

StereoResult calibrateStereo(const std::vector<Detected>& left, const std::vector<Detected>& right,
                             cv::Size imageSize, const BoardSpec& board,
                             const StereoOptions& options) {
    if (left.size() != right.size()) {
        throw CalibrateError("--left and --right must list as many images (" +
                             std::to_string(left.size()) + " and " + std::to_string(right.size()) +
                             "), in the same order");
    }
    StereoResult result;
    // The thesis's lesson (section 6.1.2): each camera alone, with every view it has.
    try {
        result.left = calibrateMono(left, imageSize, board, options.mono);
    } catch (const CalibrateError& e) {
        throw CalibrateError(std::string("left camera: ") + e.what());
    }
    try {
        result.right = calibrateMono(right, imageSize, board, options.mono);
    } catch (const CalibrateError& e) {
        throw CalibrateError(std::string("right camera: ") + e.what());
    }

    std::vector<std::vector<cv::Point3f>> objects;
    std::vector<Corners> leftPoints, rightPoints;
    std::vector<size_t> pairIndex;
    for (size_t i = 0; i < left.size(); ++i) {
        if (left[i].corners && right[i].corners) {
            objects.push_back(boardPoints(board));
            leftPoints.push_back(*left[i].corners);
            rightPoints.push_back(*right[i].corners);
            pairIndex.push_back(i);
        }
    }
    result.pairs = leftPoints.size();
    if (result.pairs < options.minPairs) {
        throw CalibrateError("only " + std::to_string(result.pairs) +
                             " view(s) show the board in both cameras; capture at least " +
                             std::to_string(options.minPairs) +
                             ", the board where the two images overlap (2 m or more away)");
    }
    cv::Mat k1(result.left.camera.cameraMatrix()), d1 = detail::distortionMat(result.left.camera);
    cv::Mat k2(result.right.camera.cameraMatrix()), d2 = detail::distortionMat(result.right.camera);
    cv::Mat r, t, e, f;
    int flags = options.joint ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC;
    if (options.mono.fixK3) {
        flags |= cv::CALIB_FIX_K3;
    }
    result.stereoRmsPx = cv::stereoCalibrate(
        objects, leftPoints, rightPoints, k1, d1, k2, d2, imageSize, r, t, e, f, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    if (options.joint) {
        result.left.camera = cameraFrom(k1, d1, imageSize);
        result.right.camera = cameraFrom(k2, d2, imageSize);
    }
    Eigen::Matrix3d rotation;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            rotation(i, j) = r.at<double>(i, j);
        }
    }
    result.extrinsics.R = calib::nearestRotation(rotation);
    result.extrinsics.T = Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
    result.baselineMm = result.extrinsics.T.norm();

    // Epipolar error on the undistorted (ideal) pixels: mean distance of a corner from the
    // line the other image's corner puts it on, per direction.
    double sumLeft = 0, sumRight = 0;
    size_t count = 0;
    for (size_t v = 0; v < leftPoints.size(); ++v) {
        std::vector<cv::Point2f> idealLeft, idealRight;
        cv::undistortPoints(leftPoints[v], idealLeft, k1, d1, cv::noArray(), k1);
        cv::undistortPoints(rightPoints[v], idealRight, k2, d2, cv::noArray(), k2);
        std::vector<cv::Vec3f> linesInRight, linesInLeft;
        cv::computeCorrespondEpilines(idealLeft, 1, f, linesInRight);
        cv::computeCorrespondEpilines(idealRight, 2, f, linesInLeft);
        for (size_t i = 0; i < idealLeft.size(); ++i) {
            const auto& lr = linesInRight[i];
            const auto& ll = linesInLeft[i];
            sumRight += std::abs(lr[0] * idealRight[i].x + lr[1] * idealRight[i].y + lr[2]);
            sumLeft += std::abs(ll[0] * idealLeft[i].x + ll[1] * idealLeft[i].y + ll[2]);
            ++count;
        }
    }
    result.epipolarLeftPx = sumLeft / static_cast<double>(count);
    result.epipolarRightPx = sumRight / static_cast<double>(count);

    // The covariance of everything together: both cameras' intrinsics, the stereo
    // extrinsics, and a board pose per view (in the left camera when the left camera saw
    // it, else in the right).
    const auto points = boardPointsEigen(board);
    std::vector<Observation> observations;
    std::vector<Eigen::Isometry3d> poses;
    size_t leftUsed = 0, rightUsed = 0;
    const Eigen::Isometry3d leftToRight = [&] {
        Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
        p.linear() = result.extrinsics.R;
        p.translation() = result.extrinsics.T;
        return p;
    }();
    for (size_t i = 0; i < left.size(); ++i) {
        const bool l = left[i].corners.has_value(), rr = right[i].corners.has_value();
        if (l) {
            const int pose = static_cast<int>(poses.size());
            poses.push_back(result.left.boardToCamera[leftUsed]);
            observations.push_back({0, pose, true, &*left[i].corners});
            if (rr) {
                observations.push_back({1, pose, true, &*right[i].corners});
            }
        } else if (rr) {
            const int pose = static_cast<int>(poses.size());
            poses.push_back(result.right.boardToCamera[rightUsed]);
            observations.push_back({1, pose, false, &*right[i].corners});
        }
        leftUsed += l ? 1 : 0;
        rightUsed += rr ? 1 : 0;
    }
    const Eigen::Index head = kStereoParamCount;
    const Eigen::Index n = head + 6 * static_cast<Eigen::Index>(poses.size());
    Eigen::VectorXd x(n), steps(n);
    x.segment<kIntrinsicCount>(0) = detail::intrinsicVector(result.left.camera);
    x.segment<kIntrinsicCount>(kIntrinsicCount) = detail::intrinsicVector(result.right.camera);
    x.segment<6>(2 * kIntrinsicCount) = detail::poseVector(leftToRight);
    steps.segment(0, kIntrinsicCount) = intrinsicSteps(options.mono.fixK3);
    steps.segment(kIntrinsicCount, kIntrinsicCount) = intrinsicSteps(options.mono.fixK3);
    appendPoseSteps(steps, 2 * kIntrinsicCount);
    for (size_t p = 0; p < poses.size(); ++p) {
        const Eigen::Index at = head + 6 * static_cast<Eigen::Index>(p);
        x.segment<6>(at) = detail::poseVector(poses[p]);
        appendPoseSteps(steps, at);
    }
    const calib::CameraModel baseLeft = result.left.camera, baseRight = result.right.camera;
    const auto residuals = [&](const Eigen::VectorXd& p) {
        const calib::CameraModel cams[2] = {
            detail::withIntrinsics(baseLeft, p.segment<kIntrinsicCount>(0)),
            detail::withIntrinsics(baseRight, p.segment<kIntrinsicCount>(kIntrinsicCount))};
        const Eigen::Isometry3d l2r = detail::poseFrom(p.segment<6>(2 * kIntrinsicCount));
        Eigen::VectorXd res(static_cast<Eigen::Index>(observations.size() * points.size() * 2));
        Eigen::Index at = 0;
        for (const auto& o : observations) {
            Eigen::Isometry3d pose = detail::poseFrom(p.segment<6>(head + 6 * o.pose));
            if (o.camera == 1 && o.poseInLeft) {
                pose = l2r * pose;
            }
            for (size_t i = 0; i < points.size(); ++i) {
                const Eigen::Vector2d px = detail::project(cams[o.camera], pose * points[i]);
                res[at++] = px.x() - (*o.corners)[i].x;
                res[at++] = px.y() - (*o.corners)[i].y;
            }
        }
        return res;
    };
    const auto lsq = detail::leastSquares(residuals, x, steps, 0);
    result.covariance = lsq.covariance.topLeftCorner(head, head);
    return result;
}

WorldResult calibrateWorld(const Corners& corners, const BoardSpec& board,
                           const calib::CameraModel& left) {
    if (corners.size() != static_cast<size_t>(board.cols * board.rows)) {
        throw CalibrateError("world: corner count does not match the board");
    }
    cv::Vec3d rvec, tvec;
    if (!cv::solvePnP(boardPoints(board), corners, left.cameraMatrix(), detail::distortionMat(left),
                      rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) {
        throw CalibrateError("world: the board's pose could not be solved");
    }
    cv::solvePnPRefineLM(boardPoints(board), corners, left.cameraMatrix(),
                         detail::distortionMat(left), rvec, tvec);
    const Eigen::Isometry3d pose = poseFromCv(rvec, tvec);
    WorldResult w;
    w.R1 = calib::nearestRotation(pose.linear());
    w.T1 = pose.translation();
    double sum = 0;
    const auto points = boardPointsEigen(board);
    for (size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector2d px = detail::project(left, pose * points[i]);
        sum += (px - Eigen::Vector2d(corners[i].x, corners[i].y)).squaredNorm();
    }
    w.rmsPx = std::sqrt(sum / static_cast<double>(points.size()));
    return w;
}

}  // namespace rosa::calibrate
