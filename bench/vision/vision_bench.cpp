// Detector and triangulation speed against bare OpenCV in the same run
// (docs/evaluation.md): the detector per 640x480 frame pair vs absdiff + threshold +
// connectedComponentsWithStats, triangulation per point vs cv::triangulatePoints.
#include "rosa/calib/calibration.h"
#include "rosa/leds/detector.h"
#include "rosa/scene/renderer.h"
#include "rosa/stereo/triangulate.h"

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <vector>

using namespace rosa;

namespace {

const calib::Calibration& calibration() {
    static const calib::Calibration c =
        calib::loadCalibration(std::string(ROSA_SOURCE_DIR) + "/data/calib/thesis-lander.yaml");
    return c;
}

// A rendered left-camera pair at 3 m, default realism.
const std::pair<cv::Mat, cv::Mat>& frames() {
    static const std::pair<cv::Mat, cv::Mat> f = [] {
        const scene::Renderer renderer(calibration());
        scene::RoverPose pose;
        pose.xMm = -3000;
        const auto a = scene::aimAt(calibration(), scene::ledPositionBase(pose, rosa::Led::Middle));
        const double b = renderer.brightnessForPeak(3300, 120);
        return std::make_pair(
            renderer.render(capture::Camera::Left, a, pose, {}, 1),
            renderer.render(capture::Camera::Left, a, pose, {{rosa::Led::Middle, {true, b}}}, 2));
    }();
    return f;
}

void detector(benchmark::State& state, leds::CentroidMethod method) {
    const auto& [off, on] = frames();
    leds::DetectorSettings settings;
    settings.method = method;
    for (auto _ : state) {
        auto d = leds::detectLed(off, on, settings);
        benchmark::DoNotOptimize(d);
    }
}

void BM_DetectorGaussianFit(benchmark::State& state) {
    detector(state, leds::CentroidMethod::GaussianFit);
}
void BM_DetectorWeighted(benchmark::State& state) {
    detector(state, leds::CentroidMethod::IntensityWeighted);
}
void BM_DetectorPlainMean(benchmark::State& state) {
    detector(state, leds::CentroidMethod::PlainMean);
}

// Four exposures of each state, averaged (the repeatability procedure): four times the
// pixels of one pair, so compare with 4x the baseline.
void BM_DetectorFourExposures(benchmark::State& state) {
    const auto& [off, on] = frames();
    const std::vector<cv::Mat> offs(4, off), ons(4, on);
    for (auto _ : state) {
        auto d = leds::detectLed(offs, ons);
        benchmark::DoNotOptimize(d);
    }
}

// A 41x41 crop around the LED (the recordings' regions): what a tracker that knows where
// to look pays per pair.
void BM_DetectorCrop(benchmark::State& state) {
    const auto& [off, on] = frames();
    const cv::Rect crop(300, 220, 41, 41);
    const cv::Mat offCrop = off(crop).clone(), onCrop = on(crop).clone();
    leds::DetectorSettings settings;
    settings.statisticsStep = 1;  // as the localizer samples a crop
    for (auto _ : state) {
        auto d = leds::detectLed(offCrop, onCrop, settings);
        if (!d.ok()) {
            state.SkipWithError("no LED in the crop");
            break;
        }
        benchmark::DoNotOptimize(d);
    }
}

// The bare OpenCV pipeline: no noise estimate, fixed threshold, largest blob's centroid.
void BM_BaselineOpenCv(benchmark::State& state) {
    const auto& [off, on] = frames();
    cv::Mat diff, mask, labels, stats, centroids;
    for (auto _ : state) {
        cv::absdiff(on, off, diff);
        cv::threshold(diff, mask, 20, 255, cv::THRESH_BINARY);
        const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
        int best = 0;
        for (int i = 1; i < n; ++i) {
            if (best == 0 ||
                stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) {
                best = i;
            }
        }
        benchmark::DoNotOptimize(best);
        benchmark::DoNotOptimize(centroids.data);
    }
}

struct Pixels {
    Eigen::Vector2d left, right;
};

Pixels pixelsOf(const Eigen::Vector3d& x) {
    const stereo::Triangulator t(calibration());
    return {t.projectLeft(x), t.projectRight(x)};
}

void triangulate(benchmark::State& state, stereo::Method method) {
    const stereo::Triangulator t(calibration());
    const Pixels p = pixelsOf({120, -80, 3500});
    for (auto _ : state) {
        auto x = t.triangulate(p.left, p.right, method);
        benchmark::DoNotOptimize(x);
    }
}

void BM_TriangulateThesis(benchmark::State& state) {
    triangulate(state, stereo::Method::Thesis);
}
void BM_TriangulateUndistorted(benchmark::State& state) {
    triangulate(state, stereo::Method::Undistorted);
}
void BM_TriangulateRefined(benchmark::State& state) {
    triangulate(state, stereo::Method::Refined);
}

// OpenCV's DLT on the same (already ideal) pixels, one point per call.
void BM_CvTriangulatePoints(benchmark::State& state) {
    const auto& c = calibration();
    cv::Mat r, tr, rt;
    cv::eigen2cv(c.stereo.R, r);
    cv::eigen2cv(c.stereo.T, tr);
    cv::hconcat(r, tr, rt);
    const cv::Mat pl = cv::Mat(c.left.cameraMatrix()) * cv::Mat::eye(3, 4, CV_64F);
    const cv::Mat pr = cv::Mat(c.right.cameraMatrix()) * rt;
    const Pixels p = pixelsOf({120, -80, 3500});
    const cv::Mat l = (cv::Mat_<double>(2, 1) << p.left.x(), p.left.y());
    const cv::Mat rr = (cv::Mat_<double>(2, 1) << p.right.x(), p.right.y());
    cv::Mat out;
    for (auto _ : state) {
        cv::triangulatePoints(pl, pr, l, rr, out);
        benchmark::DoNotOptimize(out.data);
    }
}

}  // namespace

BENCHMARK(BM_BaselineOpenCv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectorPlainMean)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectorWeighted)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectorGaussianFit)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectorFourExposures)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectorCrop)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CvTriangulatePoints)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TriangulateThesis)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TriangulateUndistorted)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TriangulateRefined)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
