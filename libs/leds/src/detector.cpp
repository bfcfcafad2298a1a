#include "rosa/leds/detector.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace rosa::leds {

const char* toString(DetectionStatus status) {
    switch (status) {
        case DetectionStatus::Ok:
            return "ok";
        case DetectionStatus::NoBlob:
            return "no blob";
        case DetectionStatus::Ambiguous:
            return "ambiguous";
        case DetectionStatus::Saturated:
            return "saturated";
        case DetectionStatus::TooLarge:
            return "too large";
        case DetectionStatus::BadInput:
            return "bad input";
    }
    return "?";
}

namespace {

cv::Mat toGrey(const cv::Mat& image) {
    if (image.channels() == 1) {
        return image;
    }
    cv::Mat grey;
    cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    return grey;
}

// Median and robust sigma (1.4826 * MAD) of the difference on a sparse grid.
std::pair<double, double> backgroundStatistics(const cv::Mat& diff, int step) {
    std::vector<int16_t> sample;
    sample.reserve(static_cast<size_t>((diff.rows / step + 1) * (diff.cols / step + 1)));
    for (int y = step / 2; y < diff.rows; y += step) {
        const auto* row = diff.ptr<int16_t>(y);
        for (int x = step / 2; x < diff.cols; x += step) {
            sample.push_back(row[x]);
        }
    }
    auto middle = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
    std::nth_element(sample.begin(), middle, sample.end());
    const int median = *middle;
    for (auto& v : sample) {
        v = static_cast<int16_t>(std::abs(v - median));
    }
    std::nth_element(sample.begin(), middle, sample.end());
    double mad = *middle;
    if (mad == 0) {
        // Under half a grey level of noise the MAD is 0: use the RMS of the small
        // deviations instead (the LED's pixels, far out, are left out).
        double sum = 0;
        size_t n = 0;
        for (auto v : sample) {
            if (v <= 3) {
                sum += static_cast<double>(v) * v;
                ++n;
            }
        }
        return {median, n ? std::sqrt(sum / static_cast<double>(n)) : 0.0};
    }
    return {median, 1.4826 * mad};
}

struct Blob {
    int label;
    double signal;
};

}  // namespace

Detection detectLed(const cv::Mat& offInput, const cv::Mat& onInput, const DetectorSettings& s) {
    Detection d;
    if (offInput.empty() || onInput.empty() || offInput.size() != onInput.size() ||
        offInput.type() != onInput.type() || offInput.depth() != CV_8U) {
        d.status = DetectionStatus::BadInput;
        d.message = "the off and on frames must be non-empty 8-bit images of one size and type";
        return d;
    }
    const cv::Mat off = toGrey(offInput);
    const cv::Mat on = toGrey(onInput);

    cv::Mat diff;
    cv::subtract(on, off, diff, cv::noArray(), CV_16S);
    const auto [median, noise] = backgroundStatistics(diff, std::max(1, s.statisticsStep));
    d.noise = noise;
    d.threshold = std::max(s.minThreshold, s.thresholdSigmas * noise);
    const double level = median + d.threshold;

    cv::Mat mask;
    cv::compare(diff, std::floor(level), mask, cv::CMP_GT);
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    d.blobCount = count - 1;
    if (d.blobCount == 0) {
        d.status = DetectionStatus::NoBlob;
        d.message = "no blob above the threshold";
        return d;
    }

    // Signal of every blob, summed over its bounding box (labels restrict to the blob).
    std::vector<Blob> blobs;
    blobs.reserve(static_cast<size_t>(d.blobCount));
    for (int label = 1; label < count; ++label) {
        const int x0 = stats.at<int>(label, cv::CC_STAT_LEFT);
        const int y0 = stats.at<int>(label, cv::CC_STAT_TOP);
        const int w = stats.at<int>(label, cv::CC_STAT_WIDTH);
        const int h = stats.at<int>(label, cv::CC_STAT_HEIGHT);
        double signal = 0;
        for (int y = y0; y < y0 + h; ++y) {
            const auto* l = labels.ptr<int>(y);
            const auto* v = diff.ptr<int16_t>(y);
            for (int x = x0; x < x0 + w; ++x) {
                if (l[x] == label) {
                    signal += v[x] - median;
                }
            }
        }
        blobs.push_back({label, signal});
    }
    std::sort(blobs.begin(), blobs.end(),
              [](const Blob& a, const Blob& b) { return a.signal > b.signal; });
    const Blob& best = blobs.front();
    const int label = best.label;
    const int x0 = stats.at<int>(label, cv::CC_STAT_LEFT);
    const int y0 = stats.at<int>(label, cv::CC_STAT_TOP);
    const int w = stats.at<int>(label, cv::CC_STAT_WIDTH);
    const int h = stats.at<int>(label, cv::CC_STAT_HEIGHT);
    d.area = stats.at<int>(label, cv::CC_STAT_AREA);
    d.signal = best.signal;

    double sumW = 0, sumWx = 0, sumWy = 0, sumX = 0, sumY = 0, peak = 0;
    int onPeak = 0;
    for (int y = y0; y < y0 + h; ++y) {
        const auto* l = labels.ptr<int>(y);
        const auto* v = diff.ptr<int16_t>(y);
        const auto* raw = on.ptr<uint8_t>(y);
        for (int x = x0; x < x0 + w; ++x) {
            if (l[x] != label) {
                continue;
            }
            const double weight = v[x] - median;
            sumW += weight;
            sumWx += weight * x;
            sumWy += weight * y;
            sumX += x;
            sumY += y;
            peak = std::max(peak, weight);
            onPeak = std::max<int>(onPeak, raw[x]);
        }
    }
    d.peak = peak;
    d.contrast = noise > 0 ? peak / noise : INFINITY;

    std::ostringstream why;
    if (d.area > s.maxAreaFraction * on.total()) {
        d.status = DetectionStatus::TooLarge;
        why << "blob of " << d.area << " pixels covers more than " << s.maxAreaFraction * 100
            << " % of the image (a light changed between the frames?)";
    } else if (blobs.size() > 1 && blobs[1].signal >= s.ambiguityRatio * best.signal) {
        d.status = DetectionStatus::Ambiguous;
        const int other = blobs[1].label;
        why << d.blobCount << " blobs; the two strongest near (" << centroids.at<double>(label, 0)
            << ", " << centroids.at<double>(label, 1) << ") and (" << centroids.at<double>(other, 0)
            << ", " << centroids.at<double>(other, 1) << ") have comparable signal";
    } else if (onPeak >= s.saturationLevel) {
        d.status = DetectionStatus::Saturated;
        why << "the lit frame reaches " << onPeak << " inside the blob (saturated)";
    } else {
        d.status = DetectionStatus::Ok;
        if (s.method == CentroidMethod::PlainMean) {
            d.centroid = {sumX / d.area, sumY / d.area};
        } else {
            d.centroid = {sumWx / sumW, sumWy / sumW};
        }
    }
    d.message = why.str();
    return d;
}

}  // namespace rosa::leds
