// `rosa calibrate mono|stereo|world|ptu|render`: calibration of the lander's stereo head
// from chessboard views (docs/calibration.md).
#include "rosa/calib/calibration.h"
#include "rosa/calibrate/calibrate.h"
#include "rosa/calibrate/live_capture.h"
#include "rosa/calibrate/views.h"
#include "rosa/camera/v4l2_camera.h"
#include "rosa/cli/command.h"
#include "rosa/core/atomic_file.h"
#include "rosa/ptu/simulator.h"
#include "rosa/scene/chessboard.h"

#include <opencv2/imgcodecs.hpp>

#include <glob.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace rosa::cli {
namespace {

struct Common {
    std::string board = "9x6";
    double square = 0;
    std::string out;
    bool* json = nullptr;  // --json
};

std::vector<std::string> expandGlob(const std::string& pattern, const std::string& option) {
    glob_t g{};
    const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
    std::vector<std::string> files;
    if (rc == 0) {
        for (size_t i = 0; i < g.gl_pathc; ++i) {
            files.emplace_back(g.gl_pathv[i]);
        }
    }
    globfree(&g);
    if (files.empty()) {
        throw UsageError(option + ": no file matches '" + pattern + "'");
    }
    return files;  // glob(3) sorts them
}

Eigen::Vector3d parseVector(const std::string& text, const std::string& what) {
    std::stringstream in(text);
    std::string part;
    std::vector<double> v;
    while (std::getline(in, part, ',')) {
        try {
            size_t used = 0;
            v.push_back(std::stod(part, &used));
            if (used != part.size()) {
                throw std::invalid_argument(part);
            }
        } catch (const std::exception&) {
            throw UsageError(what + ": '" + part + "' is not a number");
        }
    }
    if (v.size() != 3) {
        throw UsageError(what + ": expected X,Y,Z, got '" + text + "'");
    }
    return {v[0], v[1], v[2]};
}

calibrate::BoardSpec board(const Common& c) {
    try {
        return calibrate::parseBoard(c.board, c.square);
    } catch (const calibrate::CalibrateError& e) {
        throw UsageError(e.what());
    }
}

calibrate::Progress progress(const std::string& what) {
    // One line rewritten in place on a terminal; every tenth and the last into a log.
    const bool terminal = ::isatty(STDERR_FILENO) != 0;
    return [what, terminal](size_t done, size_t total) {
        if (terminal) {
            std::fprintf(stderr, "\r%s: %zu/%zu%s", what.c_str(), done, total,
                         done == total ? "\n" : "");
        } else if (done % 10 == 0 || done == total) {
            std::fprintf(stderr, "%s: %zu/%zu\n", what.c_str(), done, total);
        }
    };
}

void addCommon(CLI::App* cmd, Common& c, bool needsOut = true) {
    cmd->add_option("--board", c.board, "Inner corners COLSxROWS, e.g. 9x6")->required();
    cmd->add_option("--square", c.square, "Square size (mm; the unit of every length reported)")
        ->required();
    auto* out = cmd->add_option("--out", c.out, "File to write (never overwritten)");
    if (needsOut) {
        out->required();
    }
    c.json = addJsonFlag(cmd);
}

nlohmann::json farOffJson(const std::vector<calibrate::FarOffView>& views) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& f : views) {
        out.push_back(
            {{"view", f.source}, {"rms_px", f.rmsPx}, {"median_px", f.medianPx}, {"kept", f.kept}});
    }
    return out;
}

void printFarOff(const std::string& what, const std::vector<calibrate::FarOffView>& views) {
    for (const auto& f : views) {
        std::printf("  far off the rest (%s): %s %.2f px against a median of %.2f px: %s\n",
                    what.c_str(), f.source.c_str(), f.rmsPx, f.medianPx,
                    f.kept ? "kept (--keep-outlier-views)" : "left out");
    }
}

nlohmann::json monoJson(const calibrate::MonoResult& m) {
    nlohmann::json views = nlohmann::json::array();
    for (size_t i = 0; i < m.used.size(); ++i) {
        views.push_back({{"image", m.used[i]}, {"rms_px", m.perViewRmsPx[i]}});
    }
    const auto& c = m.camera;
    return {{"rms_px", m.rmsPx},
            {"fx", c.fx},
            {"fy", c.fy},
            {"ox", c.ox},
            {"oy", c.oy},
            {"distortion", c.distortion},
            {"sigma",
             {{"fx", m.sigma[0]},
              {"fy", m.sigma[1]},
              {"ox", m.sigma[2]},
              {"oy", m.sigma[3]},
              {"k1", m.sigma[4]},
              {"k2", m.sigma[5]},
              {"p1", m.sigma[6]},
              {"p2", m.sigma[7]},
              {"k3", m.sigma[8]}}},
            {"views", views},
            {"far_off", farOffJson(m.farOff)},
            {"not_found", m.notFound},
            {"coverage", m.coverage}};
}

void printMonoText(const std::string& name, const calibrate::MonoResult& m) {
    const auto& c = m.camera;
    std::printf("%s camera: %zu views, RMS %.3f px\n", name.c_str(), m.used.size(), m.rmsPx);
    std::printf("  fx %.2f +- %.2f  fy %.2f +- %.2f  ox %.2f +- %.2f  oy %.2f +- %.2f\n", c.fx,
                m.sigma[0], c.fy, m.sigma[1], c.ox, m.sigma[2], c.oy, m.sigma[3]);
    std::printf("  kc %.4f %.4f %.4f %.4f %.4f\n", c.distortion[0], c.distortion[1],
                c.distortion[2], c.distortion[3], c.distortion[4]);
    for (size_t i = 0; i < m.used.size(); ++i) {
        std::printf("  %-40s %.3f px\n", m.used[i].c_str(), m.perViewRmsPx[i]);
    }
    printFarOff(name + " camera", m.farOff);
    for (const auto& n : m.notFound) {
        std::printf("  no board found: %s\n", n.c_str());
    }
}

void printPrediction(const std::vector<calibrate::ErrorAtRange>& errors, const char* frame) {
    std::printf("predicted 1-sigma LED position error from this calibration (%s):\n", frame);
    for (const auto& e : errors) {
        std::printf("  %5.1f m  %8.1f mm  (%.2f %% of range)\n", e.rangeMm / 1000, e.predictedMm,
                    100 * e.predictedMm / e.rangeMm);
    }
}

// Writes only what loading accepts: the exact text is parsed with every check of
// loadCalibration() first (a value validate() passes but the text would not carry is
// refused too), then written atomically, never over a file.
void writeCalibration(const std::string& file, const calib::Calibration& c,
                      const nlohmann::json& report, const Eigen::MatrixXd& stereoCovariance) {
    const std::string text = calib::toYaml(c) + calibrate::reportYaml(report, stereoCovariance);
    try {
        calib::parseCalibration(text, file);
    } catch (const calib::CalibrationError& e) {
        throw calibrate::CalibrateError(std::string("not written: loading would refuse it: ") +
                                        e.what());
    }
    rosa::writeFileAtomically(file, text);
}

// ---- mono ----
struct MonoOptions {
    Common common;
    std::string images, cameraInfo;
    bool k3 = false, noCoverage = false, keepOutliers = false;
};

int runMono(const MonoOptions& o) {
    const auto b = board(o.common);
    cv::Size size;
    const auto views = calibrate::detectImages(expandGlob(o.images, "--images"), b, size,
                                               progress("detecting the board"));
    calibrate::MonoOptions options;
    options.fixK3 = !o.k3;
    options.requireCoverage = !o.noCoverage;
    options.keepOutliers = o.keepOutliers;
    const auto m = calibrate::calibrateMono(views, size, b, options);
    rosa::writeFileAtomically(o.common.out, calibrate::cameraYaml(m));
    if (!o.cameraInfo.empty()) {
        rosa::writeFileAtomically(o.cameraInfo, calibrate::cameraInfoYaml("camera", m.camera));
    }
    if (*o.common.json) {
        auto doc = monoJson(m);
        doc["out"] = o.common.out;
        printJson(doc);
    } else {
        printMonoText("the", m);
        std::printf("wrote %s\n", o.common.out.c_str());
    }
    return 0;
}

// ---- stereo ----
struct StereoCmdOptions {
    Common common;
    std::string left, right, lander, cameraInfo;
    bool joint = false, k3 = false, noCoverage = false, keepOutliers = false;
    double baseline = 0;
};

int runStereo(const StereoCmdOptions& o) {
    const auto b = board(o.common);
    if (!(o.baseline >= 0) || !std::isfinite(o.baseline)) {
        throw UsageError("--baseline: must be a positive length (unit of --square)");
    }
    const auto leftFiles = expandGlob(o.left, "--left");
    const auto rightFiles = expandGlob(o.right, "--right");
    try {
        calibrate::requireSamePairs(leftFiles, rightFiles);
    } catch (const calibrate::CalibrateError& e) {
        throw UsageError(e.what());
    }
    // Before an image is read: a result loading would refuse (the lander chain) is never
    // computed for nothing.
    calib::Calibration c;
    if (!o.lander.empty()) {
        c.lander = calib::loadCalibration(o.lander).lander;
    }
    cv::Size size;
    std::string sizeOrigin;
    const auto left =
        calibrate::detectImages(leftFiles, b, size, progress("left images"), &sizeOrigin);
    const auto right =
        calibrate::detectImages(rightFiles, b, size, progress("right images"), &sizeOrigin);
    calibrate::StereoOptions options;
    options.joint = o.joint;
    options.mono.fixK3 = !o.k3;
    options.mono.requireCoverage = !o.noCoverage;
    options.mono.keepOutliers = o.keepOutliers;
    options.keepOutliers = o.keepOutliers;
    options.expectedBaselineMm = o.baseline;
    const auto s = calibrate::calibrateStereo(left, right, size, b, options);

    c.left = s.left.camera;
    c.right = s.right.camera;
    c.stereo = s.extrinsics;
    const auto predicted = calibrate::predictLedError(c, s.covariance);
    nlohmann::json report = {
        {"tool", "rosa calibrate stereo"},
        {"left_rms_px", s.left.rmsPx},
        {"right_rms_px", s.right.rmsPx},
        {"stereo_rms_px", s.stereoRmsPx},
        {"epipolar_px", 0.5 * (s.epipolarLeftPx + s.epipolarRightPx)},
        {"epipolar_left_px", s.epipolarLeftPx},
        {"epipolar_right_px", s.epipolarRightPx},
        {"baseline", s.baselineMm},
        {"baseline_per_pair_median", s.perPairBaselineMedianMm},
        {"pairs", s.pairs},
        {"intrinsics", o.joint ? "joint" : "individual, fixed in the stereo step"},
        {"lander_chain", o.lander.empty() ? "identity placeholder: run rosa calibrate world"
                                          : "copied from " + o.lander}};
    report["predicted_error"] = calibrate::toJson(predicted);
    nlohmann::json perPair = nlohmann::json::array();
    for (const auto& p : s.perPair) {
        perPair.push_back({{"left", p.left},
                           {"right", p.right},
                           {"left_rms_px", p.leftRmsPx},
                           {"right_rms_px", p.rightRmsPx}});
    }
    report["per_pair"] = perPair;
    report["far_off_pairs"] = farOffJson(s.farOff);
    report["reoriented_pairs"] = s.reoriented;
    writeCalibration(o.common.out, c, report, s.covariance);
    if (!o.cameraInfo.empty()) {
        const auto rect = calibrate::rectifyStereo(c);
        rosa::writeFileAtomically(
            o.cameraInfo + "-left.yaml",
            calibrate::cameraInfoYaml("left", c.left, rect.leftR, &rect.leftP));
        rosa::writeFileAtomically(
            o.cameraInfo + "-right.yaml",
            calibrate::cameraInfoYaml("right", c.right, rect.rightR, &rect.rightP));
    }
    if (*o.common.json) {
        report["left"] = monoJson(s.left);
        report["right"] = monoJson(s.right);
        report["out"] = o.common.out;
        printJson(report);
    } else {
        printMonoText("left", s.left);
        printMonoText("right", s.right);
        std::printf(
            "stereo: %zu pairs, RMS %.3f px, epipolar %.3f px (left) %.3f px (right), "
            "baseline %.2f (each pair's own board poses: median %.2f)\n",
            s.pairs, s.stereoRmsPx, s.epipolarLeftPx, s.epipolarRightPx, s.baselineMm,
            s.perPairBaselineMedianMm);
        for (const auto& p : s.perPair) {
            std::printf("  %s + %s: %.3f / %.3f px\n", p.left.c_str(), p.right.c_str(), p.leftRmsPx,
                        p.rightRmsPx);
        }
        printFarOff("pair", s.farOff);
        if (s.reoriented > 0) {
            std::printf("  %zu pair(s) renumbered to agree (a symmetric or dim board)\n",
                        s.reoriented);
        }
        printPrediction(predicted, "left camera frame");
        std::printf(
            "wrote %s%s\n", o.common.out.c_str(),
            o.lander.empty() ? " (lander chain a placeholder: run rosa calibrate world)" : "");
    }
    return 0;
}

// ---- world ----
struct WorldOptions {
    Common common;
    std::string image, calib, t2, t3;
};

int runWorld(const WorldOptions& o) {
    const auto b = board(o.common);
    calib::Calibration c = calib::loadCalibration(o.calib);
    const cv::Mat grey = cv::imread(o.image, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) {
        throw calibrate::CalibrateError(o.image + ": not a readable image");
    }
    const auto corners = calibrate::detectBoard(grey, b);
    if (!corners) {
        throw calibrate::CalibrateError(o.image +
                                        ": no board found; hold it whole in the left image");
    }
    const auto w = calibrate::calibrateWorld(*corners, b, c.left);
    c.lander.R1 = w.R1;
    c.lander.T1 = w.T1;
    if (!o.t2.empty()) {
        c.lander.T2 = parseVector(o.t2, "--t2");
    }
    if (!o.t3.empty()) {
        c.lander.T3 = parseVector(o.t3, "--t3");
    }
    const Eigen::Vector3d centre = frames::LanderFrames(c.lander).leftCameraCentreInPtu();
    nlohmann::json report = {
        {"tool", "rosa calibrate world"}, {"world_rms_px", w.rmsPx}, {"image", o.image}};
    const auto covariance = calibrate::readStereoCovariance(o.calib);
    writeCalibration(o.common.out, c, report, covariance ? *covariance : Eigen::MatrixXd());
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r1 = w.R1;
    if (*o.common.json) {
        printJson({{"rms_px", w.rmsPx},
                   {"R1", std::vector<double>(r1.data(), r1.data() + 9)},
                   {"T1", {w.T1.x(), w.T1.y(), w.T1.z()}},
                   {"T2", {c.lander.T2.x(), c.lander.T2.y(), c.lander.T2.z()}},
                   {"T3", {c.lander.T3.x(), c.lander.T3.y(), c.lander.T3.z()}},
                   {"camera_centre_in_ptu", {centre.x(), centre.y(), centre.z()}},
                   {"out", o.common.out}});
    } else {
        std::printf("board to initial left camera (Table 4), RMS %.3f px\n", w.rmsPx);
        for (int i = 0; i < 3; ++i) {
            std::printf("  R1 [% .4f % .4f % .4f]   T1 %9.2f\n", w.R1(i, 0), w.R1(i, 1), w.R1(i, 2),
                        w.T1[i]);
        }
        std::printf("left camera centre from the PTU rotation centre: %.1f %.1f %.1f\n", centre.x(),
                    centre.y(), centre.z());
        std::printf("wrote %s\n", o.common.out.c_str());
    }
    return 0;
}

// ---- ptu ----
struct PtuCmdOptions {
    Common common;
    std::vector<std::string> captures;
    std::string calib;
};

nlohmann::json vec(const Eigen::Vector3d& v) {
    return {v.x(), v.y(), v.z()};
}

int runPtu(const PtuCmdOptions& o) {
    const auto b = board(o.common);
    const calib::Calibration c = calib::loadCalibration(o.calib);
    std::vector<std::filesystem::path> dirs(o.captures.begin(), o.captures.end());
    const auto views = calibrate::detectPtuViews(dirs, b, progress("PTU views"));
    const auto p = calibrate::calibratePtu(views, b, c);
    calib::Calibration out = c;
    out.lander = p.chain;
    const auto stereoCov = calibrate::readStereoCovariance(o.calib);
    std::vector<calibrate::ErrorAtRange> predicted;
    if (stereoCov) {
        predicted = calibrate::predictLedError(out, *stereoCov, p.covariance);
    }
    nlohmann::json report = {{"tool", "rosa calibrate ptu"},
                             {"rms_before_px", p.rmsBeforePx},
                             {"rms_after_px", p.rmsAfterPx},
                             {"agreement_before_max_mm", p.before.maxPairMm},
                             {"agreement_after_max_mm", p.after.maxPairMm},
                             {"views", p.used.size()}};
    if (stereoCov) {
        report["predicted_error"] = calibrate::toJson(predicted);
    }
    writeCalibration(o.common.out, out, report, stereoCov ? *stereoCov : Eigen::MatrixXd());
    if (*o.common.json) {
        nlohmann::json perView = nlohmann::json::array();
        for (size_t i = 0; i < p.used.size(); ++i) {
            perView.push_back({{"capture", p.used[i]}, {"rms_px", p.perViewRmsPx[i]}});
        }
        report["per_view"] = perView;
        report["not_found"] = p.notFound;
        report["camera_centre_in_ptu_before"] = vec(p.cameraCentreInPtuBefore);
        report["camera_centre_in_ptu_after"] = vec(p.cameraCentreInPtuAfter);
        report["agreement_before_rms_mm"] = p.before.rmsMm;
        report["agreement_after_rms_mm"] = p.after.rmsMm;
        report["hand_eye_initialised"] = p.handEyeInitialised;
        report["out"] = o.common.out;
        if (!stereoCov) {
            report["predicted_error"] = nullptr;
        }
        printJson(report);
    } else {
        std::printf("PTU calibration from %zu views (%s)\n", p.used.size(),
                    p.handEyeInitialised ? "robot-world/hand-eye, then joint refinement"
                                         : "joint refinement from the given chain");
        std::printf("  reprojection RMS: before %.2f px, after %.3f px\n", p.rmsBeforePx,
                    p.rmsAfterPx);
        std::printf(
            "  one point seen from every orientation: spread %.1f mm before, %.1f mm "
            "after (largest pair)\n",
            p.before.maxPairMm, p.after.maxPairMm);
        std::printf(
            "  left camera centre from the PTU rotation centre: before %.1f %.1f %.1f, "
            "after %.1f %.1f %.1f\n",
            p.cameraCentreInPtuBefore.x(), p.cameraCentreInPtuBefore.y(),
            p.cameraCentreInPtuBefore.z(), p.cameraCentreInPtuAfter.x(),
            p.cameraCentreInPtuAfter.y(), p.cameraCentreInPtuAfter.z());
        for (size_t i = 0; i < p.used.size(); ++i) {
            std::printf("  %-40s %.3f px\n", p.used[i].c_str(), p.perViewRmsPx[i]);
        }
        for (const auto& n : p.notFound) {
            std::printf("  no board found: %s\n", n.c_str());
        }
        if (stereoCov) {
            printPrediction(predicted, "base frame, pan 0 tilt 0");
        } else {
            std::printf(
                "no stereo covariance in %s (not written by rosa calibrate stereo): no "
                "error prediction\n",
                o.calib.c_str());
        }
        std::printf("wrote %s\n", o.common.out.c_str());
    }
    return 0;
}

// ---- render: calibration views with a known truth, for trying the procedure ----
struct RenderOptions {
    Common common;
    std::string calib, kind = "stereo", offset = "0,0,0";
    uint64_t seed = 1;
};

int runRender(const RenderOptions& o) {
    const auto b = board(o.common);
    calib::Calibration truth = calib::loadCalibration(o.calib);
    scene::ChessboardSpec spec;
    spec.cols = b.cols;
    spec.rows = b.rows;
    spec.squareMm = b.squareMm;
    const scene::ChessboardRenderer leftR(truth.left), rightR(truth.right);
    Eigen::Isometry3d l2r = Eigen::Isometry3d::Identity();
    l2r.linear() = truth.stereo.R;
    l2r.translation() = truth.stereo.T;
    const std::filesystem::path dir(o.common.out);
    if (std::filesystem::exists(dir) && !std::filesystem::is_empty(dir)) {
        throw calibrate::CalibrateError(dir.string() + ": exists and is not empty");
    }
    std::filesystem::create_directories(dir);
    size_t written = 0;
    if (o.kind == "stereo") {
        std::vector<Eigen::Isometry3d> poses;
        for (const auto& p : scene::calibrationPoses(truth.left, spec, 12, o.seed)) {
            poses.push_back(p);
        }
        for (const auto& p : scene::calibrationPoses(truth.right, spec, 12, o.seed + 1)) {
            poses.push_back(l2r.inverse() * p);
        }
        for (int i = 0; i < 10; ++i) {
            const Eigen::Vector2d pixel(430 + 40 * ((i % 3) - 1), 240 + 60 * ((i % 2) ? 1 : -1));
            poses.push_back(scene::boardFacing(truth.left, spec, pixel, 1600 + 80 * i,
                                               (i % 2 ? 25 : -20), (i % 3 == 0 ? 20 : -10)));
        }
        for (size_t i = 0; i < poses.size(); ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "%02zu.png", i);
            cv::imwrite((dir / ("left-" + std::string(name))).string(),
                        leftR.render(spec, poses[i], o.seed * 1000 + i));
            cv::imwrite((dir / ("right-" + std::string(name))).string(),
                        rightR.render(spec, l2r * poses[i], o.seed * 1000 + 500 + i));
            ++written;
        }
    } else if (o.kind == "ptu") {
        // The truth's camera moved by --offset (PTU frame, mm) from the file's mount.
        const Eigen::Vector3d offset = parseVector(o.offset, "--offset");
        truth.lander.T1 -= truth.lander.R1 * offset;
        const frames::LanderFrames f(truth.lander);
        const Eigen::Isometry3d boardToBase =
            f.leftCameraToBase({0, -20}) *
            scene::boardFacing(truth.left, spec, {420, 240}, 900, 0, 0);
        for (double pan : {-8.0, -3.0, 3.0, 8.0}) {
            for (double tilt : {-28.0, -20.0, -12.0}) {
                calibrate::CalibrationView view;
                view.angles = {pan, tilt};
                const Eigen::Isometry3d toLeft = f.baseToLeftCamera(view.angles) * boardToBase;
                view.left = leftR.render(spec, toLeft, o.seed * 1000 + written);
                view.right = rightR.render(spec, l2r * toLeft, o.seed * 1000 + 500 + written);
                view.truth["camera_offset_mm"] = vec(offset);
                char name[32];
                std::snprintf(name, sizeof name, "view-%02zu", written);
                calibrate::writeCalibrationView(dir / name, view);
                ++written;
            }
        }
    } else {
        throw UsageError("--kind: expected stereo or ptu, got '" + o.kind + "'");
    }
    if (*o.common.json) {
        printJson({{"out", dir.string()}, {"kind", o.kind}, {"views", written}});
    } else {
        std::printf("wrote %zu %s calibration views into %s\n", written, o.kind.c_str(),
                    dir.string().c_str());
    }
    return 0;
}

struct CaptureOptions {
    Common common;
    bool sim = false;
    int leftDevice = -1, rightDevice = -1;
    std::string ptuPort;
    std::string calib = "data/calib/thesis-lander.yaml";
    std::string pans = "-20,10,10";
    std::string tilts = "-20,-10,5";
};

// FROM,TO,STEP in degrees.
std::array<double, 3> parseRange(const std::string& text, const std::string& what) {
    const std::vector<double> v = [&] {
        std::vector<double> out;
        std::stringstream in(text);
        std::string item;
        while (std::getline(in, item, ',')) {
            try {
                std::size_t used = 0;
                out.push_back(std::stod(item, &used));
                if (used != item.size())
                    throw std::invalid_argument(item);
            } catch (const std::exception&) {
                throw UsageError(what + ": '" + item + "' is not a number");
            }
        }
        return out;
    }();
    if (v.size() != 3)
        throw UsageError(what + ": expected FROM,TO,STEP in degrees, got '" + text + "'");
    return {v[0], v[1], v[2]};
}

int runCapture(const CaptureOptions& o) {
    const calibrate::BoardSpec b = board(o.common);
    if (!o.sim && (o.leftDevice < 0 || o.rightDevice < 0))
        throw UsageError("give --sim, or both --left-device and --right-device");
    if (!o.sim && o.ptuPort.empty())
        throw UsageError("--ptu PORT is needed with real cameras (the views need its angles)");
    const auto pan = parseRange(o.pans, "--pans"), tilt = parseRange(o.tilts, "--tilts");
    std::vector<frames::PtuAngles> plan;
    try {
        plan = calibrate::ptuPlan(pan[0], pan[1], pan[2], tilt[0], tilt[1], tilt[2]);
    } catch (const calibrate::CalibrateError& e) {
        throw UsageError(e.what());
    }
    const calib::Calibration calibration = calib::loadCalibration(o.calib);
    // The PTU: the real one on its port, or the simulator on a pty (with --sim).
    std::unique_ptr<ptu::Simulator> simulator;
    std::string port = o.ptuPort;
    if (o.sim && port.empty()) {
        simulator =
            std::make_unique<ptu::Simulator>(ptu::SimulatorConfig{}, SteadyClock::instance());
        port = simulator->devicePath();
    }
    auto driver = ptu::Driver::openPort(port);
    std::unique_ptr<camera::FrameSource> left, right;
    if (o.sim) {
        scene::ChessboardSpec spec;
        spec.cols = b.cols;
        spec.rows = b.rows;
        spec.squareMm = b.squareMm;
        const Eigen::Isometry3d boardToBase = calibrate::worldBoardToBase(calibration);
        ptu::Simulator* sim = simulator.get();
        ptu::Driver* d = driver.get();
        // The angles really reached: from the simulator when it is ours, else read back.
        auto angles = [sim, d]() -> frames::PtuAngles {
            if (sim) {
                const ptu::SimulatorState st = sim->state();
                const double deg = ptu::geometryFor(sim->config().model).arcsecPerPosition / 3600;
                return {st.panPosition * deg, st.tiltPosition * deg};
            }
            const ptu::Angles a = d->position();
            return {a.panDeg, a.tiltDeg};
        };
        left = std::make_unique<calibrate::SimulatedBoardCamera>(calibration, capture::Camera::Left,
                                                                 spec, boardToBase, angles);
        right = std::make_unique<calibrate::SimulatedBoardCamera>(
            calibration, capture::Camera::Right, spec, boardToBase, angles);
    } else {
        left = std::make_unique<camera::V4l2Camera>(o.leftDevice);
        right = std::make_unique<camera::V4l2Camera>(o.rightDevice);
    }
    calibrate::CaptureSession session(o.common.out, b, left->frameSize());
    const auto views = calibrate::capturePtuViews(
        *left, *right, *driver, plan, session, SteadyClock::instance(),
        [&](const calibrate::LiveView& v) {
            // Live: this view's result and the coverage of the views so far.
            std::fprintf(stderr,
                         "view at pan %.1f tilt %.1f: board %s left, %s right; covered so far "
                         "%.0f %% left, %.0f %% right -> %s\n",
                         v.angles.panDeg, v.angles.tiltDeg,
                         v.added.leftFound ? "found" : "NOT found",
                         v.added.rightFound ? "found" : "NOT found",
                         100 * v.status["left"].value("area_fraction", 0.0),
                         100 * v.status["right"].value("area_fraction", 0.0), v.added.dir.c_str());
        });
    const nlohmann::json status = session.status();
    if (*o.common.json) {
        printJson(status);
    } else {
        std::printf("%zu views in %s\n%s\n", views.size(), o.common.out.c_str(),
                    status.dump(2).c_str());
    }
    return 0;
}

}  // namespace

void registerCalibrateCommands(CLI::App& app) {
    CLI::App* group = app.add_subcommand(
        "calibrate", "Calibrate the stereo head and the PTU from chessboard views");
    group->require_subcommand(1);

    auto mono = std::make_shared<MonoOptions>();
    CLI::App* m = group->add_subcommand("mono", "One camera from chessboard images");
    m->add_option("--images", mono->images, "Glob of the images (quote it)")->required();
    m->add_option("--camera-info", mono->cameraInfo, "Also write a ROS camera_info YAML here");
    m->add_flag("--k3", mono->k3, "Estimate k3 too (default fixed at 0)");
    m->add_flag("--no-coverage-check", mono->noCoverage, "Calibrate even with poor coverage");
    m->add_flag("--keep-outlier-views", mono->keepOutliers,
                "Keep views far off the rest (named either way; default: left out)");
    addCommon(m, mono->common);
    setAction(m, [mono] { return runMono(*mono); });

    auto stereo = std::make_shared<StereoCmdOptions>();
    CLI::App* s = group->add_subcommand("stereo",
                                        "The stereo pair (each camera alone, then the "
                                        "extrinsics with those intrinsics fixed)");
    s->add_option("--left", stereo->left, "Glob of the left images (quote it)")->required();
    s->add_option("--right", stereo->right, "Glob of the right images, same moments in order")
        ->required();
    s->add_option("--calib", stereo->lander, "Calibration file whose lander chain to keep");
    s->add_option("--camera-info", stereo->cameraInfo,
                  "Also write ROS camera_info YAML: PREFIX-left.yaml, PREFIX-right.yaml");
    s->add_flag("--joint", stereo->joint, "Refine both cameras' intrinsics with the extrinsics");
    s->add_flag("--k3", stereo->k3, "Estimate k3 too (default fixed at 0)");
    s->add_flag("--no-coverage-check", stereo->noCoverage, "Calibrate even with poor coverage");
    s->add_flag("--keep-outlier-views", stereo->keepOutliers,
                "Keep views far off the rest (named either way; default: left out)");
    s->add_option("--baseline", stereo->baseline,
                  "Measured distance between the cameras (unit of --square): refuse a result "
                  "more than 5 % off it");
    addCommon(s, stereo->common);
    setAction(s, [stereo] { return runStereo(*stereo); });

    auto world = std::make_shared<WorldOptions>();
    CLI::App* w = group->add_subcommand(
        "world", "Board to left camera at the PTU's initial orientation (Table 4)");
    w->add_option("--image", world->image, "Left image of the board, PTU at pan 0, tilt 0")
        ->required();
    w->add_option("--calib", world->calib, "Calibration file (cameras, stereo)")->required();
    w->add_option("--t2", world->t2,
                  "Measured T2 X,Y,Z mm (PTU frame to board); default: the file's");
    w->add_option("--t3", world->t3,
                  "Measured T3 X,Y,Z mm (base to PTU frame); default: the file's");
    addCommon(w, world->common);
    setAction(w, [world] { return runWorld(*world); });

    auto ptu = std::make_shared<PtuCmdOptions>();
    CLI::App* p = group->add_subcommand(
        "ptu", "The camera's pose relative to the PTU axes from board views at many angles");
    p->add_option("--captures", ptu->captures, "Calibration-view capture sets, one per angle")
        ->required();
    p->add_option("--calib", ptu->calib, "Calibration file (cameras, stereo, measured T2, T3)")
        ->required();
    addCommon(p, ptu->common);
    setAction(p, [ptu] { return runPtu(*ptu); });

    auto capture = std::make_shared<CaptureOptions>();
    CLI::App* c = group->add_subcommand(
        "capture",
        "Calibration views from the cameras with the PTU's angles of each, into capture sets "
        "(OUT/view-NNN), saying after each view whether the board was found and how well the "
        "views cover each image");
    c->add_flag("--sim", capture->sim,
                "The simulated stereo head and PTU in front of the calibration's world board");
    c->add_option("--left-device", capture->leftDevice, "Left camera's Linux device id");
    c->add_option("--right-device", capture->rightDevice, "Right camera's Linux device id");
    c->add_option("--ptu", capture->ptuPort, "The PTU's serial port (with --sim: simulated)");
    c->add_option("--calib", capture->calib, "Calibration file")->capture_default_str();
    c->add_option("--pans", capture->pans, "Pan angles FROM,TO,STEP deg")->capture_default_str();
    c->add_option("--tilts", capture->tilts, "Tilt angles FROM,TO,STEP deg")->capture_default_str();
    addCommon(c, capture->common);
    setAction(c, [capture] { return runCapture(*capture); });

    auto render = std::make_shared<RenderOptions>();
    CLI::App* r = group->add_subcommand(
        "render", "Rendered calibration views with a known truth (to try the procedure)");
    r->add_option("--calib", render->calib, "The true calibration to render with")->required();
    r->add_option("--kind", render->kind,
                  "stereo (left-NN.png, right-NN.png) or ptu (view folders)");
    r->add_option("--offset", render->offset,
                  "ptu: the true camera moved by X,Y,Z mm (PTU frame) from the file's mount");
    r->add_option("--seed", render->seed, "Noise and pose seed");
    addCommon(r, render->common);
    setAction(r, [render] { return runRender(*render); });
}

}  // namespace rosa::cli
