// calibration_eval: the calibration procedures on rendered chessboards with a known truth
// (docs/calibration.md, "Evaluation"). Prints the recovered intrinsics and extrinsics
// against the truth, the stereo residuals, the predicted LED error against the error the
// calibration really makes, and the thesis's Appendix A experiment (one point seen from
// pan 0 and 10 deg at tilt -30 deg) without and with the PTU calibration.
#include "rosa/calib/calibration.h"
#include "rosa/calibrate/calibrate.h"
#include "rosa/calibrate/opencv_sample.h"
#include "rosa/scene/chessboard.h"
#include "rosa/stereo/triangulate.h"

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

using namespace rosa;

namespace {

scene::ChessboardSpec boardSpec() {
    scene::ChessboardSpec b;
    b.cols = 9;
    b.rows = 6;
    b.squareMm = 25;
    return b;
}

calibrate::BoardSpec spec(const scene::ChessboardSpec& b) {
    return {b.cols, b.rows, b.squareMm};
}

Eigen::Isometry3d leftToRight(const calib::Calibration& c) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = c.stereo.R;
    p.translation() = c.stereo.T;
    return p;
}

std::vector<calibrate::Detected> detect(const scene::ChessboardRenderer& r,
                                        const std::vector<Eigen::Isometry3d>& poses,
                                        uint64_t seed) {
    std::vector<calibrate::Detected> out;
    for (size_t i = 0; i < poses.size(); ++i) {
        out.push_back(calibrate::detected(
            std::to_string(i),
            calibrate::findBoard(r.render(boardSpec(), poses[i], seed + i), spec(boardSpec()))));
    }
    return out;
}

// The session the operator guide asks for (docs/calibration.md): 12 views per camera
// alone, 10 where the images overlap.
calibrate::StereoResult stereoSession(const calib::Calibration& truth, uint64_t seed, bool joint) {
    const auto board = boardSpec();
    const scene::ChessboardRenderer lr(truth.left), rr(truth.right);
    const Eigen::Isometry3d l2r = leftToRight(truth);
    std::vector<Eigen::Isometry3d> toLeft;
    for (const auto& p : scene::calibrationPoses(truth.left, board, 12, seed)) {
        toLeft.push_back(p);
    }
    for (const auto& p : scene::calibrationPoses(truth.right, board, 12, seed + 1)) {
        toLeft.push_back(l2r.inverse() * p);
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 10; ++i) {
        const Eigen::Vector2d pixel(430 + 40 * ((i % 3) - 1) + 10 * u(rng),
                                    240 + 60 * ((i % 2) ? 1 : -1) + 10 * u(rng));
        toLeft.push_back(scene::boardFacing(truth.left, board, pixel, 1600 + 80 * i + 50 * u(rng),
                                            (i % 2 ? 25 : -20), (i % 3 == 0 ? 20 : -10)));
    }
    std::vector<Eigen::Isometry3d> toRight;
    for (const auto& p : toLeft) {
        toRight.push_back(l2r * p);
    }
    const auto left = detect(lr, toLeft, seed * 1000);
    const auto right = detect(rr, toRight, seed * 1000 + 500);
    calibrate::StereoOptions options;
    options.joint = joint;
    return calibrate::calibrateStereo(left, right, truth.left.imageSize, spec(board), options);
}

calib::Calibration estimatedFrom(const calib::Calibration& truth,
                                 const calibrate::StereoResult& s) {
    calib::Calibration c = truth;
    c.left = s.left.camera;
    c.right = s.right.camera;
    c.stereo = s.extrinsics;
    return c;
}

// The error the estimated calibration really makes for a point straight ahead at `range`:
// the true cameras' pixels triangulated with the estimate.
double measuredError(const calib::Calibration& truth, const calib::Calibration& est, double range) {
    const Eigen::Vector3d mid = -truth.stereo.R.transpose() * truth.stereo.T / 2;
    const Eigen::Vector3d x = mid + Eigen::Vector3d(0, 0, range);
    const stereo::Triangulator t(truth), e(est);
    const auto p = e.triangulate(t.projectLeft(x), t.projectRight(x), stereo::Method::Refined);
    return (p.leftCamera - x).norm();
}

// Real photographs: OpenCV's own stereo sample (Debian's opencv-doc), ours against the
// sample's figure computed in the same run: its own detection and calibration, and its
// calibration on our corners. Returns false (saying why) when the images are missing.
bool realPhotographs(const std::filesystem::path& dir) {
    std::vector<std::string> left, right;
    for (int id : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
        char l[32], r[32];
        std::snprintf(l, sizeof l, "left%02d.jpg", id);
        std::snprintf(r, sizeof r, "right%02d.jpg", id);
        left.push_back((dir / l).string());
        right.push_back((dir / r).string());
    }
    for (const auto* set : {&left, &right}) {
        for (const auto& f : *set) {
            if (!std::filesystem::is_regular_file(f)) {
                std::printf(
                    "\n## Real photographs\n\nskipped: %s is missing (OpenCV's stereo "
                    "sample, Debian package opencv-doc)\n",
                    f.c_str());
                return false;
            }
        }
    }
    const calibrate::BoardSpec board{9, 6, 25};
    cv::Size size;
    const auto l = calibrate::detectImages(left, board, size);
    const auto r = calibrate::detectImages(right, board, size);
    calibrate::StereoOptions options;
    options.mono.requireCoverage = false;  // the sample's views do not reach the corners
    options.refuseImplausible = false;     // print whatever comes out
    const auto ours = calibrate::calibrateStereo(l, r, size, board, options);
    // The sample itself: its detection (pairs found in both), its calibration.
    std::vector<std::vector<cv::Point2f>> sl, sr, ol, orr;
    for (size_t i = 0; i < left.size(); ++i) {
        const auto a = calibrate::sampleDetect(cv::imread(left[i], cv::IMREAD_GRAYSCALE), board);
        const auto b = calibrate::sampleDetect(cv::imread(right[i], cv::IMREAD_GRAYSCALE), board);
        if (a && b) {
            sl.push_back(*a);
            sr.push_back(*b);
        }
        if (l[i].corners && r[i].corners) {
            ol.push_back(*l[i].corners);
            orr.push_back(*r[i].corners);
        }
    }
    const auto sample = calibrate::sampleStereoCalibrate(sl, sr, size, board);
    const auto peer = calibrate::sampleStereoCalibrate(ol, orr, size, board);
    std::printf("\n## Real photographs: OpenCV's stereo sample (%s, 13 pairs, 9x6)\n\n",
                dir.c_str());
    std::printf(
        "Lengths in squares (the data do not give the square size). The sample's epipolar "
        "error adds both directions; ours is per direction.\n\n");
    std::printf("| | pairs | stereo RMS px | epipolar px | baseline (squares) | vs sample's |\n");
    std::printf("|---|---|---|---|---|---|\n");
    const double sb = sample.baseline / board.squareMm;
    std::printf(
        "| OpenCV sample (its detection, its calibration) | %zu | %.3f | %.3f | %.4f | - |\n",
        sample.pairs, sample.rmsPx, sample.epipolarPx, sb);
    std::printf(
        "| OpenCV sample's calibration on our corners | %zu | %.3f | %.3f | %.4f | %+.2f %% |\n",
        peer.pairs, peer.rmsPx, peer.epipolarPx, peer.baseline / board.squareMm,
        100 * (peer.baseline / board.squareMm - sb) / sb);
    std::printf("| rosa calibrate stereo | %zu | %.3f | %.3f / %.3f | %.4f | %+.2f %% |\n",
                ours.pairs, ours.stereoRmsPx, ours.epipolarLeftPx, ours.epipolarRightPx,
                ours.baselineMm / board.squareMm,
                100 * (ours.baselineMm / board.squareMm - sb) / sb);
    std::printf("\nEach camera alone: %.3f and %.3f px.", ours.left.rmsPx, ours.right.rmsPx);
    for (const auto* list : {&ours.left.farOff, &ours.right.farOff, &ours.farOff}) {
        for (const auto& f : *list) {
            std::printf(" Far off the rest and left out: %s (%.2f px, median %.2f px).",
                        f.source.c_str(), f.rmsPx, f.medianPx);
        }
    }
    for (const auto& p : ours.problems) {
        std::printf(" Quality gate: %s.", p.c_str());
    }
    std::printf("\n");
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"calibration_eval: calibration on rendered chessboards with a known truth"};
    std::string calibFile = "data/calib/thesis-lander.yaml";
    int seeds = 4;
    app.add_option("--calib", calibFile, "The true calibration (rendered cameras)");
    app.add_option("--seeds", seeds, "Stereo calibration sessions to average over");
    std::string sampleDir = "/usr/share/doc/opencv-doc/examples/data";
    bool realOnly = false;
    app.add_option("--sample-dir", sampleDir,
                   "OpenCV's stereo sample (left01.jpg ... right14.jpg; Debian's opencv-doc)");
    app.add_flag("--real-only", realOnly, "Only the real-photograph comparison (seconds)");
    CLI11_PARSE(app, argc, argv);
    if (realOnly) {
        return realPhotographs(sampleDir) ? 0 : 1;
    }
    const auto started = std::chrono::steady_clock::now();
    const calib::Calibration truth = calib::loadCalibration(calibFile);
    const std::vector<double> ranges{1000, 2000, 3000, 5000, 7000, 10000, 13000};

    std::printf("# Calibration on rendered chessboards (truth: %s)\n\n", calibFile.c_str());
    std::printf(
        "Board 9x6 inner corners, 25 mm squares; 640x480; PSF sigma 0.7 px, read noise "
        "1.5 DN, shot noise, uneven light; %d sessions of 34 moments each.\n\n",
        seeds);
    std::printf("## Stereo (individual intrinsics, then extrinsics with them fixed)\n\n");
    std::printf(
        "| seed | left RMS px | right RMS px | stereo RMS px | epipolar L/R px | "
        "baseline error %% | R error deg | left fx err (sigma) | left ox err (sigma) "
        "| right fx err (sigma) | right oy err (sigma) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<double> predSq(ranges.size(), 0), measSq(ranges.size(), 0);
    calibrate::StereoResult first;
    for (int s = 1; s <= seeds; ++s) {
        const auto r = stereoSession(truth, static_cast<uint64_t>(s) * 17, false);
        if (s == 1) {
            first = r;
        }
        const auto est = estimatedFrom(truth, r);
        const double baselineErr =
            100 * (r.baselineMm - truth.stereo.T.norm()) / truth.stereo.T.norm();
        const double rotErr =
            Eigen::AngleAxisd(r.extrinsics.R * truth.stereo.R.transpose()).angle() * 180 / M_PI;
        std::printf(
            "| %d | %.3f | %.3f | %.3f | %.3f / %.3f | %+.3f | %.4f | %+.2f (%.2f) | "
            "%+.2f (%.2f) | %+.2f (%.2f) | %+.2f (%.2f) |\n",
            s, r.left.rmsPx, r.right.rmsPx, r.stereoRmsPx, r.epipolarLeftPx, r.epipolarRightPx,
            baselineErr, rotErr, r.left.camera.fx - truth.left.fx, r.left.sigma[0],
            r.left.camera.ox - truth.left.ox, r.left.sigma[2], r.right.camera.fx - truth.right.fx,
            r.right.sigma[0], r.right.camera.oy - truth.right.oy, r.right.sigma[3]);
        const auto predicted = calibrate::predictLedError(est, r.covariance, {}, ranges);
        for (size_t i = 0; i < ranges.size(); ++i) {
            predSq[i] += predicted[i].predictedMm * predicted[i].predictedMm;
            const double m = measuredError(truth, est, ranges[i]);
            measSq[i] += m * m;
        }
    }
    std::printf(
        "\n## Predicted LED error (from the covariance) against the error measured with "
        "the renderer's truth\n\n");
    std::printf(
        "RMS over the %d sessions, a point straight ahead of the head, calibration error "
        "only (no centroid noise).\n\n",
        seeds);
    std::printf(
        "| range m | predicted mm | measured mm | measured / predicted |\n|---|---|---|---|\n");
    for (size_t i = 0; i < ranges.size(); ++i) {
        const double p = std::sqrt(predSq[i] / seeds), m = std::sqrt(measSq[i] / seeds);
        std::printf("| %.0f | %.1f | %.1f | %.2f |\n", ranges[i] / 1000, p, m, m / p);
    }

    // ---- PTU: the thesis's Appendix A experiment ----
    const calib::Calibration calibrated = estimatedFrom(truth, first);
    calib::Calibration ptuTruth = truth;
    const Eigen::Vector3d offset(-150, 20, 115);  // seed erratum 8: ~190 mm unmodelled
    ptuTruth.lander.T1 = truth.lander.T1 - truth.lander.R1 * offset;
    const frames::LanderFrames truthFrames(ptuTruth.lander);
    const auto board = boardSpec();
    const scene::ChessboardRenderer lr(ptuTruth.left), rr(ptuTruth.right);
    const Eigen::Isometry3d l2r = leftToRight(ptuTruth);
    const Eigen::Isometry3d boardToBase =
        truthFrames.leftCameraToBase({0, -20}) *
        scene::boardFacing(ptuTruth.left, board, {420, 240}, 900, 0, 0);
    std::vector<calibrate::PtuView> views;
    int n = 0;
    for (double pan : {-8.0, -3.0, 3.0, 8.0}) {
        for (double tilt : {-28.0, -20.0, -12.0}) {
            const frames::PtuAngles a{pan, tilt};
            const Eigen::Isometry3d toLeft = truthFrames.baseToLeftCamera(a) * boardToBase;
            calibrate::PtuView v;
            v.source = std::to_string(n);
            v.angles = a;
            v.left = calibrate::detectBoard(
                lr.render(board, toLeft, 900 + static_cast<uint64_t>(n)), spec(board));
            v.right = calibrate::detectBoard(
                rr.render(board, l2r * toLeft, 950 + static_cast<uint64_t>(n)), spec(board));
            views.push_back(v);
            ++n;
        }
    }
    // Before: the cameras from the stereo calibration, the chain the thesis's way (the
    // mount from one board image and a tape-measured T2 that misses the offset).
    const auto ptu = calibrate::calibratePtu(views, spec(board), calibrated);
    calib::Calibration after = calibrated;
    after.lander = ptu.chain;
    std::printf(
        "\n## PTU calibration (true camera %.0f mm from where the measured chain puts "
        "it)\n\n",
        offset.norm());
    std::printf(
        "%zu board views, pan -8..8, tilt -28..-12; reprojection RMS %.2f px before, "
        "%.3f px after; camera centre error %.1f mm before, %.1f mm after.\n\n",
        ptu.used.size(), ptu.rmsBeforePx, ptu.rmsAfterPx,
        (ptu.cameraCentreInPtuBefore - truthFrames.leftCameraCentreInPtu()).norm(),
        (ptu.cameraCentreInPtuAfter - truthFrames.leftCameraCentreInPtu()).norm());
    std::printf(
        "Appendix A: one point localized by stereo from pan 0 and from pan 10 deg, "
        "tilt -30 deg, both mapped to the base frame.\n\n");
    std::printf("| range m | disagreement without PTU calibration mm | with mm |\n|---|---|---|\n");
    const stereo::Triangulator trueCams(ptuTruth), estCams(calibrated);
    for (double range : {3000.0, 4000.0, 5000.0}) {
        // Straight ahead of the head midway between the two orientations.
        const Eigen::Isometry3d midToBase = truthFrames.leftCameraToBase({5, -30});
        const Eigen::Vector3d pointBase = midToBase * Eigen::Vector3d(200, 0, range);
        double d[2];
        for (int k = 0; k < 2; ++k) {
            const calib::LanderChain& chain = k == 0 ? calibrated.lander : after.lander;
            Eigen::Vector3d seen[2];
            for (int o = 0; o < 2; ++o) {
                const frames::PtuAngles a{o == 0 ? 0.0 : 10.0, -30};
                const Eigen::Vector3d x = truthFrames.baseToLeftCamera(a) * pointBase;
                const auto p =
                    estCams.triangulate(trueCams.projectLeft(x), trueCams.projectRight(x));
                seen[o] = frames::LanderFrames(chain).leftCameraToBase(a) * p.leftCamera;
            }
            d[k] = (seen[0] - seen[1]).norm();
        }
        std::printf("| %.0f | %.1f | %.1f |\n", range / 1000, d[0], d[1]);
    }
    const auto predictedPtu =
        calibrate::predictLedError(after, first.covariance, ptu.covariance, ranges);
    std::printf("\nPredicted LED error in the base frame after both calibrations: ");
    for (const auto& e : predictedPtu) {
        std::printf("%.0f m %.1f mm; ", e.rangeMm / 1000, e.predictedMm);
    }
    std::printf("\n");
    realPhotographs(sampleDir);
    std::printf("\n(%.0f s)\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    return 0;
}
