// The detector on small synthetic frames (no renderer): every failure case gets its typed
// result, and the centroid is as precise as the noise allows.
#include "rosa/leds/detector.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

using namespace rosa::leds;

namespace {

constexpr double kGround = 60;

// A Gaussian spot (sigma px, peak grey levels) at (x, y) added to `base`.
cv::Mat withSpot(const cv::Mat& base, double x, double y, double sigma, double peak) {
    cv::Mat out = base.clone();
    for (int v = 0; v < out.rows; ++v) {
        for (int u = 0; u < out.cols; ++u) {
            const double r2 = (u - x) * (u - x) + (v - y) * (v - y);
            out.at<float>(v, u) += static_cast<float>(peak * std::exp(-r2 / (2 * sigma * sigma)));
        }
    }
    return out;
}

cv::Mat ground(cv::Size size = {160, 120}) {
    cv::Mat g(size, CV_32F);
    for (int v = 0; v < g.rows; ++v) {
        for (int u = 0; u < g.cols; ++u) {
            g.at<float>(v, u) =
                static_cast<float>(kGround * (1 + 0.2 * std::sin(u * 0.05 + v * 0.03)));
        }
    }
    return g;
}

cv::Mat expose(const cv::Mat& radiance, double noise, uint64_t seed) {
    cv::RNG rng(seed);
    cv::Mat n(radiance.size(), CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    cv::Mat out;
    cv::Mat(radiance + n).convertTo(out, CV_8U);  // rounds and clips like a sensor
    return out;
}

}  // namespace

TEST(LedDetector, FindsASpotAsPreciselyAsTheNoiseAllows) {
    const double sigma = 1.0, peak = 100, noise = 1.0;
    const double x = 80.3, y = 60.7;
    // Expected centroid noise of an intensity-weighted centroid: each pixel's difference has
    // variance 2 noise^2 (two frames); sigma_c^2 = sum (u - x)^2 var / F^2 over the blob
    // (pixels above the 6-sigma threshold, where the spot exceeds ~8.5 grey levels).
    const double flux = peak * 2 * M_PI * sigma * sigma;
    double moment = 0;
    for (int v = 50; v < 72; ++v) {
        for (int u = 70; u < 92; ++u) {
            const double r2 = (u - x) * (u - x) + (v - y) * (v - y);
            if (peak * std::exp(-r2 / (2 * sigma * sigma)) > 6 * std::sqrt(2.0) * noise) {
                moment += (u - x) * (u - x);
            }
        }
    }
    const double sigmaC = std::sqrt(2 * noise * noise * moment) / flux;
    // 5 sigma of noise, plus 0.02 px for the bias of cutting the spot at the threshold.
    const double bound = 5 * sigmaC + 0.02;
    const cv::Mat g = ground();
    for (uint64_t seed = 1; seed <= 5; ++seed) {
        const Detection d = detectLed(expose(g, noise, 2 * seed),
                                      expose(withSpot(g, x, y, sigma, peak), noise, 2 * seed + 1));
        ASSERT_EQ(d.status, DetectionStatus::Ok) << d.message;
        EXPECT_NEAR(d.centroid.x, x, bound);
        EXPECT_NEAR(d.centroid.y, y, bound);
        EXPECT_EQ(d.blobCount, 1);
        EXPECT_NEAR(d.noise, std::sqrt(2.0) * noise, 0.4);
        EXPECT_GT(d.contrast, 30);
        EXPECT_GT(d.area, 5);
    }
}

TEST(LedDetector, PlainMeanIsTheThesisMethod) {
    // Noise-free: the plain mean of the blob's pixels is the mean of a symmetric pixel set,
    // so it snaps towards the pixel grid; the weighted centroid follows the spot.
    const cv::Mat g = ground();
    const cv::Mat off = expose(g, 0, 1), on = expose(withSpot(g, 80.3, 60.2, 1.2, 120), 0, 1);
    DetectorSettings plain;
    plain.method = CentroidMethod::PlainMean;
    const Detection p = detectLed(off, on, plain);
    const Detection w = detectLed(off, on);
    ASSERT_TRUE(p.ok());
    ASSERT_TRUE(w.ok());
    EXPECT_LT(std::abs(w.centroid.x - 80.3), 0.03);
    EXPECT_GT(std::abs(p.centroid.x - 80.3), std::abs(w.centroid.x - 80.3));
}

TEST(LedDetector, CopesWithAnAmbientChange) {
    // The lit frame is 2 % brighter all over: the threshold sits above the shifted median.
    const cv::Mat g = ground();
    const Detection d =
        detectLed(expose(g, 1.0, 3), expose(withSpot(g * 1.02, 40, 30, 1.0, 80), 1.0, 4));
    ASSERT_EQ(d.status, DetectionStatus::Ok) << d.message;
    EXPECT_EQ(d.blobCount, 1);
    EXPECT_NEAR(d.centroid.x, 40, 0.1);
}

TEST(LedDetector, NoBlob) {
    const cv::Mat g = ground();
    const Detection d = detectLed(expose(g, 1.0, 5), expose(g, 1.0, 6));
    EXPECT_EQ(d.status, DetectionStatus::NoBlob);
    EXPECT_FALSE(d.ok());
    EXPECT_FALSE(d.message.empty());
}

TEST(LedDetector, TwoComparableBlobsAreAmbiguous) {
    const cv::Mat g = ground();
    const cv::Mat on = withSpot(withSpot(g, 40, 30, 1.0, 80), 120, 90, 1.0, 60);
    const Detection d = detectLed(expose(g, 1.0, 7), expose(on, 1.0, 8));
    EXPECT_EQ(d.status, DetectionStatus::Ambiguous);
    EXPECT_EQ(d.blobCount, 2);
    EXPECT_NE(d.message.find("comparable"), std::string::npos);
    // A faint reflection (under a quarter of the signal) does not make it ambiguous.
    const cv::Mat faint = withSpot(withSpot(g, 40, 30, 1.0, 80), 120, 90, 1.0, 15);
    const Detection f = detectLed(expose(g, 1.0, 7), expose(faint, 1.0, 8));
    EXPECT_EQ(f.status, DetectionStatus::Ok);
    EXPECT_NEAR(f.centroid.x, 40, 0.1);
}

TEST(LedDetector, SaturatedSpotIsFoundFromItsRim) {
    // A spot four times brighter than the sensor's range (a close LED at full brightness):
    // the plateau clips, yet the unclipped rim puts the centre where it is. The plain mean
    // of the clipped blob would also be near, but a fit of the clipped data would not.
    const cv::Mat g = ground();
    for (const auto& [x, y] : {std::pair{40.3, 30.6}, std::pair{100.8, 70.2}}) {
        const Detection d =
            detectLed(expose(g, 1.0, 9), expose(withSpot(g, x, y, 1.5, 800), 1.0, 10));
        ASSERT_EQ(d.status, DetectionStatus::Ok) << d.message;
        EXPECT_TRUE(d.saturated);
        EXPECT_GE(d.saturatedPixels, 5);
        EXPECT_NE(d.message.find("saturated"), std::string::npos);
        EXPECT_NEAR(d.centroid.x, x, 0.05);
        EXPECT_NEAR(d.centroid.y, y, 0.05);
    }
    // Below clipping the flag stays down.
    const Detection fine =
        detectLed(expose(g, 1.0, 9), expose(withSpot(g, 40, 30, 1.5, 120), 1.0, 10));
    ASSERT_TRUE(fine.ok());
    EXPECT_FALSE(fine.saturated);
    EXPECT_EQ(fine.saturatedPixels, 0);
}

TEST(LedDetector, AmbiguousKeepsEachCandidateWithItsCentroid) {
    const cv::Mat g = ground();
    const cv::Mat on = withSpot(withSpot(g, 40.2, 30.4, 1.0, 80), 120.7, 90.1, 1.0, 60);
    const Detection d = detectLed(expose(g, 1.0, 7), expose(on, 1.0, 8));
    ASSERT_EQ(d.status, DetectionStatus::Ambiguous);
    ASSERT_EQ(d.candidates.size(), 2u);
    EXPECT_NEAR(d.candidates[0].centroid.x, 40.2, 0.1);  // strongest first
    EXPECT_NEAR(d.candidates[0].centroid.y, 30.4, 0.1);
    EXPECT_NEAR(d.candidates[1].centroid.x, 120.7, 0.1);
    EXPECT_GT(d.candidates[0].signal, d.candidates[1].signal);
}

TEST(LedDetector, ImageFillingBlob) {
    const cv::Mat g = ground();
    cv::Mat lit = g.clone();
    lit(cv::Rect(10, 10, 120, 90)) += 50;  // a lamp switched on between the frames
    const Detection d = detectLed(expose(g, 1.0, 11), expose(lit, 1.0, 12));
    EXPECT_EQ(d.status, DetectionStatus::TooLarge);
    EXPECT_NE(d.message.find("whole frame"), std::string::npos);
    cv::Mat patch = g.clone();
    patch(cv::Rect(10, 10, 60, 40)) += 50;  // a lit patch of 12 % of the image
    const Detection p = detectLed(expose(g, 1.0, 11), expose(patch, 1.0, 12));
    EXPECT_EQ(p.status, DetectionStatus::TooLarge);
    EXPECT_NE(p.message.find("covers"), std::string::npos);
}

TEST(LedDetector, BadInput) {
    const cv::Mat a(120, 160, CV_8U, cv::Scalar(10)), b(100, 160, CV_8U, cv::Scalar(10));
    EXPECT_EQ(detectLed(a, b).status, DetectionStatus::BadInput);
    EXPECT_EQ(detectLed(cv::Mat(), a).status, DetectionStatus::BadInput);
}

TEST(LedDetector, ColourFramesAreConvertedToGrey) {
    const cv::Mat g = ground();
    cv::Mat off, on;
    cv::cvtColor(expose(g, 1.0, 13), off, cv::COLOR_GRAY2BGR);
    cv::cvtColor(expose(withSpot(g, 50, 50, 1.0, 90), 1.0, 14), on, cv::COLOR_GRAY2BGR);
    const Detection d = detectLed(off, on);
    ASSERT_TRUE(d.ok()) << d.message;
    EXPECT_NEAR(d.centroid.y, 50, 0.1);
}

TEST(LedDetector, AveragingExposuresDividesTheNoise) {
    // A faint spot in strong noise: the centroid's scatter over trials falls as 1/sqrt(n).
    const double x = 80.4, y = 60.6, noise = 3.0;
    const cv::Mat g = ground();
    const cv::Mat lit = withSpot(g, x, y, 1.0, 40);
    const auto scatter = [&](int exposures) {
        double sum = 0, noiseSum = 0;
        const int trials = 40;
        uint64_t seed = 1000 * static_cast<uint64_t>(exposures);
        for (int t = 0; t < trials; ++t) {
            std::vector<cv::Mat> off, on;
            for (int k = 0; k < exposures; ++k) {
                off.push_back(expose(g, noise, seed++));
                on.push_back(expose(lit, noise, seed++));
            }
            const Detection d = detectLed(off, on);
            EXPECT_TRUE(d.ok()) << d.message;
            sum +=
                (d.centroid.x - x) * (d.centroid.x - x) + (d.centroid.y - y) * (d.centroid.y - y);
            noiseSum += d.noise;
        }
        return std::pair<double, double>(std::sqrt(sum / trials), noiseSum / trials);
    };
    const auto [one, noiseOne] = scatter(1);
    const auto [four, noiseFour] = scatter(4);
    // Expected ratio 0.5; 40 trials leave the ratio uncertain by ~16 %.
    EXPECT_LT(four, 0.7 * one) << one << " px from 1 exposure, " << four << " px from 4";
    EXPECT_NEAR(noiseOne, std::sqrt(2.0) * noise, 0.15 * std::sqrt(2.0) * noise);
    EXPECT_NEAR(noiseFour, std::sqrt(2.0) * noise / 2, 0.15 * std::sqrt(2.0) * noise / 2);
}

TEST(LedDetector, OneExposureEachIsTheTwoFrameCall) {
    const cv::Mat g = ground();
    const cv::Mat off = expose(g, 1.0, 21), on = expose(withSpot(g, 70.2, 40.9, 1.0, 90), 1.0, 22);
    const Detection pair = detectLed(off, on);
    const Detection stack = detectLed(std::vector<cv::Mat>{off}, std::vector<cv::Mat>{on});
    ASSERT_TRUE(pair.ok());
    EXPECT_EQ(pair.centroid, stack.centroid);
    EXPECT_EQ(pair.area, stack.area);
}

TEST(LedDetector, SaturationInAnyExposureIsFlagged) {
    // Three exposures below clipping and one that clips: the average would not reach 255,
    // but its centroid would still be biased.
    const cv::Mat g = ground();
    std::vector<cv::Mat> off, on;
    for (uint64_t k = 0; k < 4; ++k) {
        off.push_back(expose(g, 1.0, 30 + k));
        on.push_back(expose(withSpot(g, 40, 30, 1.2, k == 2 ? 400 : 150), 1.0, 40 + k));
    }
    const Detection clipped = detectLed(off, on);
    ASSERT_EQ(clipped.status, DetectionStatus::Ok) << clipped.message;
    EXPECT_TRUE(clipped.saturated);
    EXPECT_NEAR(clipped.centroid.x, 40, 0.1);
    on[2] = expose(withSpot(g, 40, 30, 1.2, 150), 1.0, 50);
    const Detection clean = detectLed(off, on);
    ASSERT_EQ(clean.status, DetectionStatus::Ok);
    EXPECT_FALSE(clean.saturated);
}

TEST(LedDetector, ExposureStacksMustMatch) {
    const cv::Mat a(120, 160, CV_8U, cv::Scalar(10)), b(100, 160, CV_8U, cv::Scalar(10));
    EXPECT_EQ(detectLed(std::vector<cv::Mat>{a, a}, std::vector<cv::Mat>{a, b}).status,
              DetectionStatus::BadInput);
    EXPECT_EQ(detectLed(std::vector<cv::Mat>{}, std::vector<cv::Mat>{a}).status,
              DetectionStatus::BadInput);
    const cv::Mat f(120, 160, CV_32F, cv::Scalar(10));
    EXPECT_EQ(detectLed(std::vector<cv::Mat>{f, f}, std::vector<cv::Mat>{f, f}).status,
              DetectionStatus::BadInput);
}
