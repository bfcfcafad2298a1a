#include "rosa/calibrate/calibrate.h"

#include "model.h"

#include <opencv2/calib3d.hpp>

#include <cmath>

namespace rosa::calibrate {

namespace {

Eigen::Isometry3d leftToRight(const calib::Calibration& c) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = c.stereo.R;
    p.translation() = c.stereo.T;
    return p;
}

Eigen::Isometry3d mountOf(const calib::LanderChain& chain) {
    return frames::LanderFrames(chain).ptuToLeftCamera();
}

// Base -> left camera at `angles` for a mount (PTU moved frame -> left camera):
// P_c = mount * Rot^T * (P_b + T3), the inverse of LanderFrames::leftCameraToBase.
Eigen::Isometry3d baseToLeft(const Eigen::Isometry3d& mount, const frames::PtuAngles& a,
                             const calib::LanderChain& chain) {
    Eigen::Isometry3d rot = Eigen::Isometry3d::Identity();
    rot.linear() = frames::ptuRotation(chain.panSign * a.panDeg, a.tiltDeg);
    Eigen::Isometry3d toPtu = Eigen::Isometry3d::Identity();
    toPtu.translation() = chain.T3;
    return mount * rot.inverse() * toPtu;
}

// Board -> left camera for one view, from the left image if it has the board, else from
// the right one through the stereo extrinsics.
std::optional<Eigen::Isometry3d> boardToLeftByPnP(const PtuView& view, const BoardSpec& board,
                                                  const calib::Calibration& c) {
    const Corners* corners = view.left ? &*view.left : (view.right ? &*view.right : nullptr);
    if (!corners) {
        return std::nullopt;
    }
    const calib::CameraModel& cam = view.left ? c.left : c.right;
    cv::Vec3d rvec, tvec;
    if (!cv::solvePnP(boardPoints(board), *corners, cam.cameraMatrix(), detail::distortionMat(cam),
                      rvec, tvec)) {
        return std::nullopt;
    }
    cv::solvePnPRefineLM(boardPoints(board), *corners, cam.cameraMatrix(),
                         detail::distortionMat(cam), rvec, tvec);
    const Eigen::Isometry3d pose = detail::poseFromCv(rvec, tvec);
    return view.left ? pose : leftToRight(c).inverse() * pose;
}

struct Problem {
    const std::vector<PtuView>& views;
    std::vector<Eigen::Vector3d> points;
    const calib::Calibration& calibration;
    Eigen::Isometry3d l2r;

    // Parameters: mount (6) then board -> base (6).
    Eigen::VectorXd residuals(const Eigen::VectorXd& p) const {
        const Eigen::Isometry3d mount = detail::poseFrom(p.segment<6>(0));
        const Eigen::Isometry3d board = detail::poseFrom(p.segment<6>(6));
        std::vector<double> r;
        for (const auto& v : views) {
            const Eigen::Isometry3d toLeft =
                baseToLeft(mount, v.angles, calibration.lander) * board;
            const Eigen::Isometry3d toRight = l2r * toLeft;
            for (int cam = 0; cam < 2; ++cam) {
                const auto& corners = cam == 0 ? v.left : v.right;
                if (!corners) {
                    continue;
                }
                const auto& model = cam == 0 ? calibration.left : calibration.right;
                const Eigen::Isometry3d& pose = cam == 0 ? toLeft : toRight;
                for (size_t i = 0; i < points.size(); ++i) {
                    const Eigen::Vector2d px = detail::project(model, pose * points[i]);
                    r.push_back(px.x() - (*corners)[i].x);
                    r.push_back(px.y() - (*corners)[i].y);
                }
            }
        }
        return Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
    }

    // RMS per image point (pixel distance) of one view.
    double viewRms(const Eigen::VectorXd& p, size_t index) const {
        const std::vector<PtuView> one{views[index]};
        const Problem single{one, points, calibration, l2r};
        const Eigen::VectorXd r = single.residuals(p);
        return std::sqrt(r.squaredNorm() / (static_cast<double>(r.size()) / 2));
    }
};

Eigen::VectorXd poseSteps(int blocks) {
    Eigen::VectorXd s(6 * blocks);
    for (int b = 0; b < blocks; ++b) {
        s.segment(6 * b, 3).setConstant(1e-7);
        s.segment(6 * b + 3, 3).setConstant(1e-4);
    }
    return s;
}

double pointRms(const Eigen::VectorXd& residuals) {
    return std::sqrt(residuals.squaredNorm() / std::max<double>(1.0, residuals.size() / 2.0));
}

}  // namespace

PointAgreement pointAgreement(const std::vector<Eigen::Vector3d>& positions) {
    PointAgreement a;
    if (positions.empty()) {
        return a;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : positions) {
        mean += p;
    }
    mean /= static_cast<double>(positions.size());
    double sum = 0;
    for (size_t i = 0; i < positions.size(); ++i) {
        sum += (positions[i] - mean).squaredNorm();
        for (size_t j = i + 1; j < positions.size(); ++j) {
            a.maxPairMm = std::max(a.maxPairMm, (positions[i] - positions[j]).norm());
        }
    }
    a.rmsMm = std::sqrt(sum / static_cast<double>(positions.size()));
    return a;
}

Eigen::Vector3d boardCentreInBase(const PtuView& view, const BoardSpec& board,
                                  const calib::Calibration& calibration,
                                  const calib::LanderChain& chain) {
    const auto pose = boardToLeftByPnP(view, board, calibration);
    if (!pose) {
        throw CalibrateError(view.source + ": no board pose");
    }
    const Eigen::Vector3d centre((board.cols - 1) * board.squareMm / 2,
                                 (board.rows - 1) * board.squareMm / 2, 0);
    return frames::LanderFrames(chain).leftCameraToBase(view.angles) * (*pose * centre);
}

PtuResult calibratePtu(const std::vector<PtuView>& allViews, const BoardSpec& board,
                       const calib::Calibration& calibration, const PtuOptions& options) {
    PtuResult result;
    std::vector<PtuView> views;
    double panMin = 1e9, panMax = -1e9, tiltMin = 1e9, tiltMax = -1e9;
    for (const auto& v : allViews) {
        if (!v.left && !v.right) {
            result.notFound.push_back(v.source);
            continue;
        }
        views.push_back(v);
        result.used.push_back(v.source);
        panMin = std::min(panMin, v.angles.panDeg);
        panMax = std::max(panMax, v.angles.panDeg);
        tiltMin = std::min(tiltMin, v.angles.tiltDeg);
        tiltMax = std::max(tiltMax, v.angles.tiltDeg);
    }
    std::vector<std::string> missing;
    if (views.size() < options.minViews) {
        missing.push_back("capture " + std::to_string(options.minViews - views.size()) +
                          " more PTU orientation(s) with the board in view (" +
                          std::to_string(views.size()) + " of at least " +
                          std::to_string(options.minViews) + ")");
    }
    if (views.empty() || panMax - panMin < options.minPanSpanDeg) {
        missing.push_back("spread the pan angles over at least " +
                          std::to_string(static_cast<int>(options.minPanSpanDeg)) +
                          " deg, the board staying in view");
    }
    if (views.empty() || tiltMax - tiltMin < options.minTiltSpanDeg) {
        missing.push_back("spread the tilt angles over at least " +
                          std::to_string(static_cast<int>(options.minTiltSpanDeg)) +
                          " deg (pan and tilt both, or the axes' offsets are not observable)");
    }
    if (!missing.empty()) {
        std::string message = "not enough PTU views for a calibration:";
        for (const auto& m : missing) {
            message += "\n  " + m;
        }
        for (const auto& n : result.notFound) {
            message += "\n  no board found in " + n;
        }
        throw CalibrateError(message);
    }

    Problem problem{views, {}, calibration, leftToRight(calibration)};
    for (const auto& p : boardPoints(board)) {
        problem.points.emplace_back(p.x, p.y, p.z);
    }
    std::vector<Eigen::Isometry3d> boardToLeft;
    for (const auto& v : views) {
        const auto pose = boardToLeftByPnP(v, board, calibration);
        if (!pose) {
            throw CalibrateError(v.source + ": the board's pose could not be solved");
        }
        boardToLeft.push_back(*pose);
    }
    const auto residuals = [&](const Eigen::VectorXd& p) { return problem.residuals(p); };

    // Before: the given chain, with only the board's place fitted.
    const Eigen::Isometry3d givenMount = mountOf(calibration.lander);
    const frames::LanderFrames given(calibration.lander);
    Eigen::VectorXd start(12);
    start.segment<6>(0) = detail::poseVector(givenMount);
    start.segment<6>(6) =
        detail::poseVector(given.leftCameraToBase(views[0].angles) * boardToLeft[0]);
    Eigen::VectorXd boardOnly = poseSteps(2);
    boardOnly.segment<6>(0).setZero();
    const auto before = detail::leastSquares(residuals, start, boardOnly, 50);
    result.rmsBeforePx = pointRms(residuals(before.x));

    // Robot-world/hand-eye (Shah): "world" the board, "base" the PTU's initial frame,
    // "gripper" its moved frame, which only rotates: P_gripper = Rot^T P_base.
    Eigen::VectorXd init = before.x;
    try {
        std::vector<cv::Mat> rWorld2Cam, tWorld2Cam, rBase2Gripper, tBase2Gripper;
        for (size_t i = 0; i < views.size(); ++i) {
            cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F), rg(3, 3, CV_64F);
            const Eigen::Matrix3d rot =
                frames::ptuRotation(calibration.lander.panSign * views[i].angles.panDeg,
                                    views[i].angles.tiltDeg)
                    .transpose();
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) {
                    r.at<double>(a, b) = boardToLeft[i].linear()(a, b);
                    rg.at<double>(a, b) = rot(a, b);
                }
                t.at<double>(a) = boardToLeft[i].translation()[a];
            }
            rWorld2Cam.push_back(r);
            tWorld2Cam.push_back(t);
            rBase2Gripper.push_back(rg);
            tBase2Gripper.push_back(cv::Mat::zeros(3, 1, CV_64F));
        }
        cv::Mat rB2W, tB2W, rG2C, tG2C;
        cv::calibrateRobotWorldHandEye(rWorld2Cam, tWorld2Cam, rBase2Gripper, tBase2Gripper, rB2W,
                                       tB2W, rG2C, tG2C);
        Eigen::Isometry3d mount = Eigen::Isometry3d::Identity(), ptuToBoard = mount;
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 3; ++b) {
                mount.linear()(a, b) = rG2C.at<double>(a, b);
                ptuToBoard.linear()(a, b) = rB2W.at<double>(a, b);
            }
            mount.translation()[a] = tG2C.at<double>(a);
            ptuToBoard.translation()[a] = tB2W.at<double>(a);
        }
        mount.linear() = calib::nearestRotation(mount.linear());
        ptuToBoard.linear() = calib::nearestRotation(ptuToBoard.linear());
        Eigen::Isometry3d baseToPtu = Eigen::Isometry3d::Identity();
        baseToPtu.translation() = calibration.lander.T3;
        Eigen::VectorXd handEye(12);
        handEye.segment<6>(0) = detail::poseVector(mount);
        handEye.segment<6>(6) = detail::poseVector(baseToPtu.inverse() * ptuToBoard.inverse());
        const Eigen::VectorXd r = residuals(handEye);
        if (handEye.allFinite() && r.allFinite() &&
            r.squaredNorm() < residuals(init).squaredNorm()) {
            init = handEye;
            result.handEyeInitialised = true;
        }
    } catch (const cv::Exception&) {
        // Degenerate for hand-eye: the joint refinement starts from the given chain.
    }

    // The joint refinement of the mount and the board's place.
    const auto after = detail::leastSquares(residuals, init, poseSteps(2), 100);
    result.rmsAfterPx = pointRms(residuals(after.x));
    result.covariance = after.covariance.topLeftCorner(6, 6);
    result.ptuToLeftCamera = detail::poseFrom(after.x.segment<6>(0));
    result.ptuToLeftCamera.linear() = calib::nearestRotation(result.ptuToLeftCamera.linear());
    result.boardToBase = detail::poseFrom(after.x.segment<6>(6));
    for (size_t i = 0; i < views.size(); ++i) {
        result.perViewRmsPx.push_back(problem.viewRms(after.x, i));
    }

    result.chain = calibration.lander;
    result.chain.R1 = result.ptuToLeftCamera.linear();
    result.chain.T1 = result.ptuToLeftCamera.translation() - result.chain.R1 * result.chain.T2;
    result.cameraCentreInPtuBefore = given.leftCameraCentreInPtu();
    result.cameraCentreInPtuAfter = frames::LanderFrames(result.chain).leftCameraCentreInPtu();

    std::vector<Eigen::Vector3d> pBefore, pAfter;
    for (const auto& v : views) {
        pBefore.push_back(boardCentreInBase(v, board, calibration, calibration.lander));
        pAfter.push_back(boardCentreInBase(v, board, calibration, result.chain));
    }
    result.before = pointAgreement(pBefore);
    result.after = pointAgreement(pAfter);
    return result;
}

}  // namespace rosa::calibrate
