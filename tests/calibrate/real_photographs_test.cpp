// The stereo calibration on real photographs we did not make: OpenCV's own stereo sample
// (real_photographs.h says where they come from; every test skips, saying so, without
// them). Issue 18: on these, `rosa calibrate stereo` gave each camera a good fit and then a
// stereo RMS of 43 px and a fifth of the baseline, because the detector numbered the
// corners of a board held on its side from different ends in the two images.
#include "real_photographs.h"

#include "rosa/calibrate/calibrate.h"
#include "rosa/calibrate/opencv_sample.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

using namespace rosa;

namespace {

const calibrate::BoardSpec kBoard{9, 6, 25};

#define REQUIRE_SAMPLE(var)                                   \
    const auto var = rosa::testing::openCvSample();           \
    if (!var) {                                               \
        GTEST_SKIP() << rosa::testing::openCvSampleMissing(); \
    }

cv::Mat grey(const std::string& file) {
    cv::Mat g = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (g.empty()) {
        throw std::runtime_error(file + ": not readable");
    }
    return g;
}

double rmsDistance(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
    double sum = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        sum += std::pow(cv::norm(a[i] - b[i]), 2);
    }
    return std::sqrt(sum / static_cast<double>(a.size()));
}

// The sample, detected once for the whole file (the tests run under ASan too).
struct Detections {
    std::vector<calibrate::Detected> left, right;
    cv::Size size;
};
const Detections& sampleDetections(const rosa::testing::OpenCvSample& sample) {
    static const Detections d = [&] {
        Detections out;
        out.left = calibrate::detectImages(sample.left, kBoard, out.size);
        out.right = calibrate::detectImages(sample.right, kBoard, out.size);
        return out;
    }();
    return d;
}

calibrate::StereoOptions sampleOptions() {
    calibrate::StereoOptions o;
    o.mono.requireCoverage = false;  // the sample's 13 views do not reach the image corners
    o.mono.minViews = 10;
    return o;
}

}  // namespace

// Both detectors find every board, number it from different ends (the cause), and
// canonicalOrder() gives the same corners whichever found them.
TEST(RealPhotographs, BothDetectorsGiveTheSameCanonicalCorners) {
    REQUIRE_SAMPLE(sample);
    for (const auto* set : {&sample->left, &sample->right}) {
        for (const auto& file : *set) {
            const cv::Mat g = grey(file);
            const auto sb = calibrate::findBoard(g, kBoard, calibrate::Detector::SectorBased);
            const auto classic = calibrate::findBoard(g, kBoard, calibrate::Detector::Classic);
            ASSERT_TRUE(sb && classic) << file;
            EXPECT_TRUE(sb->orientedByColour) << file;
            EXPECT_TRUE(classic->orientedByColour) << file;
            // The same numbering: a board numbered from another end moves its corners by
            // tens of pixels; the detectors' sub-pixel differences (JPEG, blur) stay at 1-2.
            EXPECT_LT(rmsDistance(sb->corners, classic->corners), 3.0) << file;
        }
    }
    // The premise: the detectors' own numbering (before canonicalOrder()) differs, here
    // from opposite ends of the board.
    const cv::Mat g = grey(sample->left[0]);
    std::vector<cv::Point2f> a, b;
    ASSERT_TRUE(cv::findChessboardCornersSB(g, {9, 6}, a, cv::CALIB_CB_NORMALIZE_IMAGE));
    ASSERT_TRUE(cv::findChessboardCorners(
        g, {9, 6}, b, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE));
    EXPECT_GT(cv::norm(a.front() - b.front()), 100.0);
    EXPECT_LT(cv::norm(a.front() - b.back()), 3.0);
}

// The numbering belongs to the board, not to where it lies in the image: turning the
// photograph a quarter, a half and three quarters of a turn moves every corner with it.
// (The old rule, "the end nearer the image's top-left first", renumbered the board in
// two of the three.)
TEST(RealPhotographs, TurningThePhotographKeepsTheNumbering) {
    REQUIRE_SAMPLE(sample);
    const cv::Mat g = grey(sample->left[1]);  // left02.jpg: the board on its side
    const auto upright = calibrate::detectBoard(g, kBoard);
    ASSERT_TRUE(upright);
    const std::pair<cv::RotateFlags, const char*> turns[] = {
        {cv::ROTATE_90_CLOCKWISE, "90"},
        {cv::ROTATE_180, "180"},
        {cv::ROTATE_90_COUNTERCLOCKWISE, "270"}};
    for (const auto& [flag, name] : turns) {
        cv::Mat turned;
        cv::rotate(g, turned, flag);
        const auto corners = calibrate::detectBoard(turned, kBoard);
        ASSERT_TRUE(corners) << name;
        std::vector<cv::Point2f> expected;
        for (const auto& p : *upright) {
            const float w = static_cast<float>(g.cols - 1), h = static_cast<float>(g.rows - 1);
            expected.push_back(flag == cv::ROTATE_90_CLOCKWISE ? cv::Point2f(h - p.y, p.x)
                               : flag == cv::ROTATE_180        ? cv::Point2f(w - p.x, h - p.y)
                                                               : cv::Point2f(p.y, w - p.x));
        }
        EXPECT_LT(rmsDistance(*corners, expected), 0.5) << name << " deg";
    }
}

// The issue's target: meet or beat OpenCV's own sample on the same photographs. The peer
// is OpenCV's stereoCalibrate run the way the sample runs it, in this same test, on the
// same corners.
TEST(RealPhotographs, StereoMeetsOpenCvsOwnSample) {
    REQUIRE_SAMPLE(sample);
    const auto& d = sampleDetections(*sample);
    const auto result =
        calibrate::calibrateStereo(d.left, d.right, d.size, kBoard, sampleOptions());
    std::vector<std::vector<cv::Point2f>> l, r;
    for (size_t i = 0; i < d.left.size(); ++i) {
        ASSERT_TRUE(d.left[i].corners && d.right[i].corners) << d.left[i].source;
        l.push_back(*d.left[i].corners);
        r.push_back(*d.right[i].corners);
    }
    const auto peer = calibrate::sampleStereoCalibrate(l, r, d.size, kBoard);
    std::printf(
        "ours: stereo RMS %.3f px over %zu pairs, baseline %.3f; OpenCV's sample on "
        "the same corners: RMS %.3f px over %zu pairs, baseline %.3f\n",
        result.stereoRmsPx, result.pairs, result.baselineMm, peer.rmsPx, peer.pairs, peer.baseline);
    EXPECT_LE(result.stereoRmsPx, 0.50);
    EXPECT_LE(result.stereoRmsPx, peer.rmsPx);
    EXPECT_NEAR(result.baselineMm, peer.baseline, 0.015 * peer.baseline);
    EXPECT_LT(result.epipolarLeftPx, 0.5);
    EXPECT_LT(result.epipolarRightPx, 0.5);
    EXPECT_TRUE(result.problems.empty());
    EXPECT_GE(result.pairs, 12u);
    // Every pair has its residuals, and the fit agrees with the pairs' own baselines.
    EXPECT_EQ(result.perPair.size(), result.pairs);
    EXPECT_NEAR(result.baselineMm, result.perPairBaselineMedianMm,
                0.05 * result.perPairBaselineMedianMm);
}

// The issue's bad result, rebuilt: the corners numbered by the old rule (the end nearer the
// image's top-left first, each image alone), which turns pairs 02 and 07 end for end in
// one camera only. Far-off pairs are named and left out by default; kept, the result is
// refused by the quality gate, saying what is wrong, instead of being returned.
TEST(RealPhotographs, TheIssuesBadNumberingIsNamedOrRefused) {
    REQUIRE_SAMPLE(sample);
    auto left = sampleDetections(*sample).left;
    auto right = sampleDetections(*sample).right;
    const cv::Size size = sampleDetections(*sample).size;
    size_t turned = 0;
    for (auto* set : {&left, &right}) {
        for (auto& v : *set) {
            auto& c = *v.corners;
            if (c.front().x + c.front().y > c.back().x + c.back().y) {
                std::reverse(c.begin(), c.end());
                ++turned;
            }
            v.orientedByColour = true;  // as the old detector claimed: no pair repair
        }
    }
    ASSERT_GT(turned, 0u);

    const auto named = calibrate::calibrateStereo(left, right, size, kBoard, sampleOptions());
    // Named wherever they were found far off: by a camera alone (left02.jpg is blurred), or
    // as a pair.
    std::vector<std::string> farOff;
    for (const auto* list : {&named.left.farOff, &named.right.farOff, &named.farOff}) {
        for (const auto& f : *list) {
            farOff.push_back(f.source);
            EXPECT_FALSE(f.kept);
        }
    }
    ASSERT_GE(farOff.size(), 2u);
    const auto has = [&](const std::string& part) {
        return std::any_of(farOff.begin(), farOff.end(),
                           [&](const std::string& s) { return s.find(part) != std::string::npos; });
    };
    EXPECT_TRUE(has("02.jpg")) << ::testing::PrintToString(farOff);
    EXPECT_TRUE(has("left07.jpg + ") && has("right07.jpg")) << ::testing::PrintToString(farOff);
    EXPECT_LE(named.stereoRmsPx, 0.5);

    auto keep = sampleOptions();
    keep.keepOutliers = true;
    keep.mono.keepOutliers = true;
    try {
        calibrate::calibrateStereo(left, right, size, kBoard, keep);
        FAIL() << "the 43 px result was returned";
    } catch (const calibrate::CalibrateError& e) {
        const std::string m = e.what();
        std::printf("%s\n", m.c_str());
        EXPECT_NE(m.find("stereo RMS"), std::string::npos) << m;
        EXPECT_NE(m.find("epipolar"), std::string::npos) << m;
        EXPECT_NE(m.find("baseline"), std::string::npos) << m;
        EXPECT_NE(m.find("left02.jpg"), std::string::npos) << m;  // the worst pairs named
        EXPECT_NE(m.find("what to do"), std::string::npos) << m;
    }
    // Not refusing: the problems are still listed with the result.
    keep.refuseImplausible = false;
    const auto kept = calibrate::calibrateStereo(left, right, size, kBoard, keep);
    EXPECT_GT(kept.stereoRmsPx, 10.0);
    EXPECT_GE(kept.problems.size(), 3u);
}
