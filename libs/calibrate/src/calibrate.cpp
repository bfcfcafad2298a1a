#include "rosa/calibrate/calibrate.h"

#include "model.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace rosa::calibrate {

using detail::poseFromCv;

Detected detected(std::string source, const std::optional<BoardDetection>& detection) {
    Detected d;
    d.source = std::move(source);
    if (detection) {
        d.corners = detection->corners;
        d.detector = detection->detector;
        d.orientedByColour = detection->orientedByColour;
    }
    return d;
}

std::vector<Detected> detectImages(const std::vector<std::string>& files, const BoardSpec& board,
                                   cv::Size& imageSize, const Progress& progress,
                                   std::string* sizeOrigin) {
    std::vector<Detected> out;
    std::string origin = sizeOrigin != nullptr ? *sizeOrigin : std::string();
    for (size_t i = 0; i < files.size(); ++i) {
        const cv::Mat grey = cv::imread(files[i], cv::IMREAD_GRAYSCALE);
        if (grey.empty()) {
            throw CalibrateError(files[i] + ": not a readable image");
        }
        if (imageSize.area() == 0) {
            imageSize = grey.size();
            origin = files[i];
        } else if (grey.size() != imageSize) {
            throw CalibrateError(
                files[i] + ": " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                " differs from the " + std::to_string(imageSize.width) + "x" +
                std::to_string(imageSize.height) + " of " +
                (origin.empty() ? std::string("the other images") : origin) +
                " (every image of a calibration must come from cameras at one resolution)");
        }
        out.push_back(detected(files[i], findBoard(grey, board)));
        if (progress) {
            progress(i + 1, files.size());
        }
    }
    if (sizeOrigin != nullptr) {
        *sizeOrigin = origin;
    }
    return out;
}

size_t orientPairs(std::vector<Detected>& left, std::vector<Detected>& right) {
    size_t turned = 0;
    for (size_t i = 0; i < std::min(left.size(), right.size()); ++i) {
        Detected& l = left[i];
        Detected& r = right[i];
        if (!l.corners || !r.corners || (l.orientedByColour && r.orientedByColour) ||
            l.corners->size() != r.corners->size()) {
            continue;
        }
        const cv::Point2f dl = l.corners->back() - l.corners->front();
        const cv::Point2f dr = r.corners->back() - r.corners->front();
        if (dl.dot(dr) >= 0) {
            continue;
        }
        Detected& turn = r.orientedByColour ? l : r;  // the one the image rule oriented
        std::reverse(turn.corners->begin(), turn.corners->end());
        ++turned;
    }
    return turned;
}

namespace {

std::string baseName(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Each name without the prefix and suffix every name of the list shares ("07" of
// left07.jpg among left01.jpg ... left14.jpg).
std::vector<std::string> distinctParts(const std::vector<std::string>& paths) {
    std::vector<std::string> names;
    for (const auto& p : paths) {
        names.push_back(baseName(p));
    }
    if (names.size() < 2) {
        return names;
    }
    size_t prefix = names.front().size(), suffix = names.front().size();
    for (const auto& n : names) {
        size_t k = 0;
        while (k < prefix && k < n.size() && n[k] == names.front()[k]) {
            ++k;
        }
        prefix = k;
        k = 0;
        while (k < suffix && k < n.size() && k < names.front().size() &&
               n[n.size() - 1 - k] == names.front()[names.front().size() - 1 - k]) {
            ++k;
        }
        suffix = k;
    }
    std::vector<std::string> out;
    for (const auto& n : names) {
        const size_t from = std::min(prefix, n.size());
        const size_t to = n.size() - std::min(suffix, n.size() - from);
        out.push_back(n.substr(from, to - from));
    }
    return out;
}

}  // namespace

void requireSamePairs(const std::vector<std::string>& left, const std::vector<std::string>& right) {
    if (left.size() == right.size()) {
        return;
    }
    const auto lk = distinctParts(left), rk = distinctParts(right);
    std::vector<std::string> alone;
    for (size_t i = 0; i < left.size(); ++i) {
        if (std::find(rk.begin(), rk.end(), lk[i]) == rk.end()) {
            alone.push_back(left[i] + " (left)");
        }
    }
    for (size_t i = 0; i < right.size(); ++i) {
        if (std::find(lk.begin(), lk.end(), rk[i]) == lk.end()) {
            alone.push_back(right[i] + " (right)");
        }
    }
    if (alone.empty()) {  // the names do not tell: the longer list's tail
        const auto& longer = left.size() > right.size() ? left : right;
        for (size_t i = std::min(left.size(), right.size()); i < longer.size(); ++i) {
            alone.push_back(longer[i] + (&longer == &left ? " (left)" : " (right)"));
        }
    }
    std::string message = "--left lists " + std::to_string(left.size()) + " image(s) and --right " +
                          std::to_string(right.size()) +
                          ": they must be the same moments in the same order (left-NN with "
                          "right-NN). Without a partner:";
    const size_t shown = std::min<size_t>(alone.size(), 20);
    for (size_t i = 0; i < shown; ++i) {
        message += "\n  " + alone[i];
    }
    if (shown < alone.size()) {
        message += "\n  ... and " + std::to_string(alone.size() - shown) + " more";
    }
    throw CalibrateError(message);
}

namespace {

double medianOf(std::vector<double> v) {
    if (v.empty()) {
        return 0;
    }
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2 == 1) {
        return *mid;
    }
    return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

std::vector<size_t> farOff(const std::vector<double>& rmsPx) {
    const double limit = std::max(kOutlierFactor * medianOf(rmsPx), kOutlierFloorPx);
    std::vector<size_t> out;
    for (size_t i = 0; i < rmsPx.size(); ++i) {
        if (!(rmsPx[i] <= limit)) {
            out.push_back(i);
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

namespace {

// One calibration of one camera from the views not in `excluded` (indices into views).
MonoResult monoOnce(const std::vector<Detected>& views, cv::Size imageSize, const BoardSpec& board,
                    const MonoOptions& options, const std::vector<size_t>& excluded) {
    MonoResult result;
    std::vector<std::vector<cv::Point3f>> objects;
    std::vector<Corners> images;
    Coverage coverage(imageSize, board);
    for (size_t index = 0; index < views.size(); ++index) {
        const auto& v = views[index];
        if (!v.corners) {
            result.notFound.push_back(v.source);
            continue;
        }
        if (std::find(excluded.begin(), excluded.end(), index) != excluded.end()) {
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
    if (images.empty() && excluded.empty()) {
        throw CalibrateError(
            "no board found in any of the " + std::to_string(views.size()) +
            " image(s): check that --board gives the board's inner corners (COLSxROWS: 9x6 for "
            "a board of 10 x 7 squares) and that the board is whole and sharp in the images:" +
            listOf(result.notFound));
    }
    if (tooFew || (options.requireCoverage && !missing.empty())) {
        std::string message = "not enough for a calibration (" + std::to_string(images.size()) +
                              " view(s) with the board found" +
                              (excluded.empty() ? std::string()
                                                : ", " + std::to_string(excluded.size()) +
                                                      " far off the rest left out") +
                              "):" + listOf(missing);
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

}  // namespace

MonoResult calibrateMono(const std::vector<Detected>& views, cv::Size imageSize,
                         const BoardSpec& board, const MonoOptions& options) {
    MonoResult all = monoOnce(views, imageSize, board, options, {});
    const auto bad = farOff(all.perViewRmsPx);
    if (bad.empty()) {
        return all;
    }
    // Indices of the used views in `views`.
    std::vector<size_t> usedIndex;
    for (size_t i = 0; i < views.size(); ++i) {
        if (views[i].corners) {
            usedIndex.push_back(i);
        }
    }
    const double median = medianOf(all.perViewRmsPx);
    std::vector<FarOffView> named;
    std::vector<size_t> excluded;
    for (const size_t b : bad) {
        named.push_back({all.used[b], all.perViewRmsPx[b], median, options.keepOutliers});
        excluded.push_back(usedIndex[b]);
    }
    if (options.keepOutliers) {
        all.farOff = named;
        return all;
    }
    MonoResult kept = monoOnce(views, imageSize, board, options, excluded);
    kept.farOff = named;
    return kept;
}

namespace {

struct StereoFit {
    cv::Mat k1, d1, k2, d2, r, t, e, f, perView;
    double rms = 0;
};

StereoFit fitStereo(const std::vector<Corners>& leftPoints, const std::vector<Corners>& rightPoints,
                    const MonoResult& left, const MonoResult& right, cv::Size imageSize,
                    const BoardSpec& board, const StereoOptions& options) {
    StereoFit fit;
    fit.k1 = cv::Mat(left.camera.cameraMatrix());
    fit.d1 = detail::distortionMat(left.camera);
    fit.k2 = cv::Mat(right.camera.cameraMatrix());
    fit.d2 = detail::distortionMat(right.camera);
    const std::vector<std::vector<cv::Point3f>> objects(leftPoints.size(), boardPoints(board));
    int flags = options.joint ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC;
    if (options.mono.fixK3) {
        flags |= cv::CALIB_FIX_K3;
    }
    fit.rms = cv::stereoCalibrate(
        objects, leftPoints, rightPoints, fit.k1, fit.d1, fit.k2, fit.d2, imageSize, fit.r, fit.t,
        fit.e, fit.f, fit.perView, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    return fit;
}

// Index of each view among the views `mono` used (-1: not used).
std::vector<long> usedIndex(const std::vector<Detected>& views) {
    std::vector<long> out;
    long next = 0;
    for (const auto& v : views) {
        out.push_back(v.corners ? next++ : -1);
    }
    return out;
}

// The views with those `mono` left out far off the rest taken as boardless.
std::vector<Detected> withoutFarOff(std::vector<Detected> views, const MonoResult& mono) {
    for (auto& v : views) {
        for (const auto& f : mono.farOff) {
            if (!f.kept && f.source == v.source) {
                v.corners.reset();
            }
        }
    }
    return views;
}

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

}  // namespace

std::vector<std::string> stereoQualityProblems(const StereoResult& s,
                                               const StereoOptions& options) {
    std::vector<std::string> problems;
    const auto bad = [](double v, double limit) { return !(std::isfinite(v) && v <= limit); };
    if (bad(s.stereoRmsPx, options.maxStereoRmsPx)) {
        problems.push_back("stereo RMS " + fixed(s.stereoRmsPx, 2) + " px is above " +
                           fixed(options.maxStereoRmsPx, 2) + " px (each camera alone: " +
                           fixed(s.left.rmsPx, 2) + " and " + fixed(s.right.rmsPx, 2) + " px)");
    }
    if (bad(s.epipolarLeftPx, options.maxEpipolarPx) ||
        bad(s.epipolarRightPx, options.maxEpipolarPx)) {
        problems.push_back("epipolar error " + fixed(s.epipolarLeftPx, 2) + " px (left), " +
                           fixed(s.epipolarRightPx, 2) + " px (right) is above " +
                           fixed(options.maxEpipolarPx, 2) + " px");
    }
    if (!std::isfinite(s.baselineMm) || !(s.baselineMm > 0)) {
        problems.push_back("baseline " + fixed(s.baselineMm, 3) + " is not a length");
    } else {
        if (s.perPairBaselineMedianMm > 0) {
            const double off =
                std::abs(s.baselineMm - s.perPairBaselineMedianMm) / s.perPairBaselineMedianMm;
            if (bad(off, options.maxBaselineDisagreement)) {
                problems.push_back("baseline " + fixed(s.baselineMm, 3) + " disagrees by " +
                                   fixed(100 * off, 1) + " % with " +
                                   fixed(s.perPairBaselineMedianMm, 3) +
                                   ", the median over the pairs of the baseline each pair's own "
                                   "board poses give (limit " +
                                   fixed(100 * options.maxBaselineDisagreement, 1) + " %)");
            }
        }
        if (options.expectedBaselineMm > 0) {
            const double off =
                std::abs(s.baselineMm - options.expectedBaselineMm) / options.expectedBaselineMm;
            if (bad(off, 0.05)) {
                problems.push_back("baseline " + fixed(s.baselineMm, 3) + " is " +
                                   fixed(100 * off, 1) + " % off the measured " +
                                   fixed(options.expectedBaselineMm, 3) + " (limit 5 %)");
            }
        }
    }
    return problems;
}

StereoResult calibrateStereo(const std::vector<Detected>& leftIn,
                             const std::vector<Detected>& rightIn, cv::Size imageSize,
                             const BoardSpec& board, const StereoOptions& options) {
    {
        std::vector<std::string> l, r;
        for (const auto& d : leftIn) {
            l.push_back(d.source);
        }
        for (const auto& d : rightIn) {
            r.push_back(d.source);
        }
        requireSamePairs(l, r);
    }
    StereoResult result;
    std::vector<Detected> left = leftIn, right = rightIn;
    result.reoriented = orientPairs(left, right);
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
    // From here on, a view a camera left out counts as not seen by it.
    left = withoutFarOff(std::move(left), result.left);
    right = withoutFarOff(std::move(right), result.right);
    const auto leftUsedIndex = usedIndex(left), rightUsedIndex = usedIndex(right);

    std::vector<size_t> pairIndex;
    for (size_t i = 0; i < left.size(); ++i) {
        if (left[i].corners && right[i].corners) {
            pairIndex.push_back(i);
        }
    }
    const auto pointsOf = [&](const std::vector<size_t>& pairs, bool ofLeft) {
        std::vector<Corners> out;
        for (const size_t i : pairs) {
            out.push_back(ofLeft ? *left[i].corners : *right[i].corners);
        }
        return out;
    };
    const auto requireEnough = [&](size_t pairs, size_t farOff) {
        if (pairs < options.minPairs) {
            throw CalibrateError(
                "only " + std::to_string(pairs) + " view(s) show the board in both cameras" +
                (farOff > 0 ? " (" + std::to_string(farOff) + " far off the rest left out)"
                            : std::string()) +
                "; capture at least " + std::to_string(options.minPairs) +
                ", the board where the two images overlap (2 m or more away)");
        }
    };
    requireEnough(pairIndex.size(), 0);
    StereoFit fit = fitStereo(pointsOf(pairIndex, true), pointsOf(pairIndex, false), result.left,
                              result.right, imageSize, board, options);
    // Pairs far off the rest: named, and left out unless kept.
    {
        std::vector<double> worst;
        for (int v = 0; v < fit.perView.rows; ++v) {
            worst.push_back(std::max(fit.perView.at<double>(v, 0), fit.perView.at<double>(v, 1)));
        }
        const auto bad = farOff(worst);
        const double median = medianOf(worst);
        std::vector<size_t> kept;
        for (size_t v = 0; v < pairIndex.size(); ++v) {
            const bool isBad = std::find(bad.begin(), bad.end(), v) != bad.end();
            if (isBad) {
                result.farOff.push_back(
                    {left[pairIndex[v]].source + " + " + right[pairIndex[v]].source, worst[v],
                     median, options.keepOutliers});
            }
            if (!isBad || options.keepOutliers) {
                kept.push_back(pairIndex[v]);
            }
        }
        if (kept.size() != pairIndex.size()) {
            requireEnough(kept.size(), pairIndex.size() - kept.size());
            pairIndex = kept;
            fit = fitStereo(pointsOf(pairIndex, true), pointsOf(pairIndex, false), result.left,
                            result.right, imageSize, board, options);
        }
    }
    const std::vector<Corners> leftPoints = pointsOf(pairIndex, true);
    const std::vector<Corners> rightPoints = pointsOf(pairIndex, false);
    result.pairs = pairIndex.size();
    result.stereoRmsPx = fit.rms;
    for (size_t v = 0; v < pairIndex.size(); ++v) {
        result.perPair.push_back({left[pairIndex[v]].source, right[pairIndex[v]].source,
                                  fit.perView.at<double>(static_cast<int>(v), 0),
                                  fit.perView.at<double>(static_cast<int>(v), 1)});
    }
    const cv::Mat &k1 = fit.k1, &d1 = fit.d1, &k2 = fit.k2, &d2 = fit.d2, &r = fit.r, &t = fit.t,
                  &f = fit.f;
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

    // Each pair's own baseline, from the two cameras' board poses alone: the fit's must be
    // of their size (a fit bent by views that do not belong together is not).
    {
        std::vector<double> baselines;
        for (const size_t i : pairIndex) {
            const long li = leftUsedIndex[i], ri = rightUsedIndex[i];
            if (li < 0 || ri < 0) {
                continue;
            }
            const Eigen::Isometry3d l2r =
                result.right.boardToCamera[static_cast<size_t>(ri)] *
                result.left.boardToCamera[static_cast<size_t>(li)].inverse();
            baselines.push_back(l2r.translation().norm());
        }
        result.perPairBaselineMedianMm = medianOf(baselines);
    }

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

    // The quality gate: an implausible result is never returned for writing.
    result.problems = stereoQualityProblems(result, options);
    if (options.refuseImplausible && !result.problems.empty()) {
        std::string message = "the stereo calibration is implausible and is refused:";
        for (const auto& p : result.problems) {
            message += "\n  - " + p;
        }
        std::vector<size_t> order(result.perPair.size());
        for (size_t i = 0; i < order.size(); ++i) {
            order[i] = i;
        }
        const auto worstOf = [&](size_t i) {
            return std::max(result.perPair[i].leftRmsPx, result.perPair[i].rightRmsPx);
        };
        std::sort(order.begin(), order.end(),
                  [&](size_t a, size_t b) { return worstOf(a) > worstOf(b); });
        message += "\nthe pairs with the largest residuals:";
        for (size_t k = 0; k < std::min<size_t>(3, order.size()); ++k) {
            const auto& p = result.perPair[order[k]];
            message += "\n  " + p.left + " + " + p.right + ": " + fixed(p.leftRmsPx, 2) + " / " +
                       fixed(p.rightRmsPx, 2) + " px";
        }
        message +=
            "\nwhat to do: check that --left and --right list the same moments in the same "
            "order, that --board is the board's inner-corner count, and that every pair shows "
            "the whole board sharp in both images; take out or retake the pairs above, or "
            "capture a new set (docs/calibration.md)";
        throw CalibrateError(message);
    }

    // The covariance of everything together: both cameras' intrinsics, the stereo
    // extrinsics, and a board pose per view (in the left camera when the left camera saw
    // it, else in the right).
    const auto points = boardPointsEigen(board);
    std::vector<Observation> observations;
    std::vector<Eigen::Isometry3d> poses;
    size_t leftUsed = 0, rightUsed = 0;
    const auto paired = [&](size_t i) {
        return std::find(pairIndex.begin(), pairIndex.end(), i) != pairIndex.end();
    };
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
            if (rr && paired(i)) {
                observations.push_back({1, pose, true, &*right[i].corners});
            }
        }
        if (rr && (!l || !paired(i))) {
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
