#include "rosa/leds/detector.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>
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

// Median and robust sigma (1.4826 * MAD) of on - off on a sparse grid.
template <typename Pixel>
std::pair<double, double> backgroundStatistics(const cv::Mat& off, const cv::Mat& on, int step) {
    std::vector<float> sample;
    sample.reserve(static_cast<size_t>((on.rows / step + 1) * (on.cols / step + 1)));
    for (int y = step / 2; y < on.rows; y += step) {
        const auto* a = on.ptr<Pixel>(y);
        const auto* b = off.ptr<Pixel>(y);
        for (int x = step / 2; x < on.cols; x += step) {
            sample.push_back(static_cast<float>(a[x]) - static_cast<float>(b[x]));
        }
    }
    auto middle = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
    std::nth_element(sample.begin(), middle, sample.end());
    const float median = *middle;
    for (auto& v : sample) {
        v = std::abs(v - median);
    }
    std::nth_element(sample.begin(), middle, sample.end());
    const double mad = *middle;
    if (mad == 0) {
        // Under half a grey level of noise the MAD of whole grey levels is 0: use the RMS
        // of the small deviations instead (the LED's pixels, far out, are left out).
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

// Gauss-Newton fit of b + a exp(-r^2 / 2 s^2) centred at (x0, y0) to diff - median over
// the window. Returns false (and leaves `centre` alone) if it does not converge inside it.
// Pixels where `litPeak` reaches `saturationLevel` are left out of the fit: a clipped
// plateau says nothing about the height of the spot, while its unclipped rim still follows
// the Gaussian and carries the centre.
template <typename Pixel>
bool fitGaussian(const cv::Mat& off, const cv::Mat& on, const cv::Mat& litPeak, int saturationLevel,
                 double median, const cv::Rect& window, cv::Point2d& centre, double sigma0,
                 double amplitude0) {
    Eigen::Matrix<double, 5, 1> p;
    p << centre.x, centre.y, amplitude0, sigma0, 0.0;
    const int n = window.area();
    Eigen::Matrix<double, Eigen::Dynamic, 5> j(n, 5);
    Eigen::VectorXd r(n);
    for (int iteration = 0; iteration < 15; ++iteration) {
        int k = 0;
        const double inv2s2 = 1.0 / (2 * p(3) * p(3));
        for (int y = window.y; y < window.y + window.height; ++y) {
            const auto* a = on.ptr<Pixel>(y);
            const auto* b = off.ptr<Pixel>(y);
            const auto* lit = litPeak.ptr<uint8_t>(y);
            for (int x = window.x; x < window.x + window.width; ++x, ++k) {
                if (lit[x] >= saturationLevel) {
                    r(k) = 0;
                    j.row(k).setZero();
                    continue;
                }
                const double dx = x - p(0), dy = y - p(1);
                const double e = std::exp(-(dx * dx + dy * dy) * inv2s2);
                const double model = p(4) + p(2) * e;
                r(k) = (static_cast<double>(a[x]) - b[x] - median) - model;
                const double ae = p(2) * e;
                j(k, 0) = ae * dx * 2 * inv2s2;
                j(k, 1) = ae * dy * 2 * inv2s2;
                j(k, 2) = e;
                j(k, 3) = ae * (dx * dx + dy * dy) / (p(3) * p(3) * p(3));
                j(k, 4) = 1.0;
            }
        }
        const Eigen::Matrix<double, 5, 5> normal = j.transpose() * j;
        const Eigen::Matrix<double, 5, 1> step = normal.ldlt().solve(j.transpose() * r);
        if (!step.allFinite()) {
            return false;
        }
        p += step;
        if (p(3) < 0.2 || p(3) > window.width || p(2) <= 0) {
            return false;
        }
        if (step.head<2>().norm() < 1e-5) {
            break;
        }
    }
    if (p(0) < window.x || p(0) > window.x + window.width - 1 || p(1) < window.y ||
        p(1) > window.y + window.height - 1) {
        return false;
    }
    centre = {p(0), p(1)};
    return true;
}

struct Blob {
    int label;
    double signal;
};

// `off` and `on` are grey images of one size, 8-bit (single frames) or float (averaged
// exposures); `litPeak` is the 8-bit image saturation is judged on.
template <typename Pixel>
Detection detectIn(const cv::Mat& off, const cv::Mat& on, const cv::Mat& litPeak,
                   const DetectorSettings& s) {
    Detection d;
    // The LED only adds light: for 8-bit frames a saturating difference (as cheap as absdiff)
    // is all the threshold needs; signed values are read from the frames where they matter.
    cv::Mat diff;
    cv::subtract(on, off, diff);
    const auto [median, noise] =
        backgroundStatistics<Pixel>(off, on, std::max(1, s.statisticsStep));
    d.noise = noise;
    d.threshold = std::max(s.minThreshold, s.thresholdSigmas * noise);
    if (std::abs(median) > s.maxBackgroundShift) {
        d.status = DetectionStatus::TooLarge;
        d.message = "the whole frame changed by " + std::to_string(median) +
                    " grey levels between the frames (a light changed?)";
        return d;
    }
    const double level = median + d.threshold;

    cv::Mat mask;
    if constexpr (std::is_same_v<Pixel, uint8_t>) {
        cv::threshold(diff, mask, std::max(0.0, std::floor(level)), 255, cv::THRESH_BINARY);
    } else {
        cv::threshold(diff, mask, level, 255, cv::THRESH_BINARY);
        mask.convertTo(mask, CV_8U);
    }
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
            const auto* a = on.ptr<Pixel>(y);
            const auto* b = off.ptr<Pixel>(y);
            for (int x = x0; x < x0 + w; ++x) {
                if (l[x] == label) {
                    signal += static_cast<double>(a[x]) - b[x] - median;
                }
            }
        }
        blobs.push_back({label, signal});
    }
    std::sort(blobs.begin(), blobs.end(),
              [](const Blob& a, const Blob& b) { return a.signal > b.signal; });
    // The centroid and quality of one blob.
    const auto measure = [&](const Blob& blob) {
        const int x0 = stats.at<int>(blob.label, cv::CC_STAT_LEFT);
        const int y0 = stats.at<int>(blob.label, cv::CC_STAT_TOP);
        const int w = stats.at<int>(blob.label, cv::CC_STAT_WIDTH);
        const int h = stats.at<int>(blob.label, cv::CC_STAT_HEIGHT);
        Candidate c;
        c.area = stats.at<int>(blob.label, cv::CC_STAT_AREA);
        c.signal = blob.signal;
        double sumW = 0, sumWx = 0, sumWy = 0, sumX = 0, sumY = 0;
        int clipped = 0;
        for (int y = y0; y < y0 + h; ++y) {
            const auto* l = labels.ptr<int>(y);
            const auto* a = on.ptr<Pixel>(y);
            const auto* b = off.ptr<Pixel>(y);
            const auto* lit = litPeak.ptr<uint8_t>(y);
            for (int x = x0; x < x0 + w; ++x) {
                if (l[x] != blob.label) {
                    continue;
                }
                const double weight = static_cast<double>(a[x]) - b[x] - median;
                sumW += weight;
                sumWx += weight * x;
                sumWy += weight * y;
                sumX += x;
                sumY += y;
                c.peak = std::max(c.peak, weight);
                clipped += lit[x] >= s.saturationLevel ? 1 : 0;
            }
        }
        c.saturated = clipped > 0;
        if (s.method == CentroidMethod::PlainMean) {
            c.centroid = {sumX / c.area, sumY / c.area};
        } else {
            c.centroid = {sumWx / sumW, sumWy / sumW};
        }
        if (s.method == CentroidMethod::GaussianFit) {
            // Window: the blob's box grown by its own size (at least 3 px), so the fit sees
            // the wings and the background around the spot.
            const int grow = std::max(3, (std::max(w, h) + 1) / 2 + 1);
            const cv::Rect window = cv::Rect(x0 - grow, y0 - grow, w + 2 * grow, h + 2 * grow) &
                                    cv::Rect(0, 0, diff.cols, diff.rows);
            const double sigma0 = std::max(0.6, std::sqrt(c.area / M_PI) / 2);
            fitGaussian<Pixel>(off, on, litPeak, s.saturationLevel, median, window, c.centroid,
                               sigma0, c.peak);
        }
        return std::pair<Candidate, int>{c, clipped};
    };

    const Blob& best = blobs.front();
    d.area = stats.at<int>(best.label, cv::CC_STAT_AREA);
    d.signal = best.signal;

    std::ostringstream why;
    if (d.area > s.maxAreaFraction * on.total()) {
        d.status = DetectionStatus::TooLarge;
        why << "blob of " << d.area << " pixels covers more than " << s.maxAreaFraction * 100
            << " % of the image (a light changed between the frames?)";
    } else if (blobs.size() > 1 && blobs[1].signal >= s.ambiguityRatio * best.signal) {
        d.status = DetectionStatus::Ambiguous;
        const std::size_t keep =
            std::min(blobs.size(), static_cast<std::size_t>(std::max(1, s.maxCandidates)));
        for (std::size_t i = 0; i < keep; ++i) {
            d.candidates.push_back(measure(blobs[i]).first);
        }
        d.peak = d.candidates.front().peak;
        d.contrast = noise > 0 ? d.peak / noise : INFINITY;
        why << d.blobCount << " blobs; the two strongest near (" << d.candidates[0].centroid.x
            << ", " << d.candidates[0].centroid.y << ") and (" << d.candidates[1].centroid.x << ", "
            << d.candidates[1].centroid.y << ") have comparable signal";
    } else {
        const auto [c, clipped] = measure(best);
        d.status = DetectionStatus::Ok;
        d.centroid = c.centroid;
        d.peak = c.peak;
        d.contrast = noise > 0 ? c.peak / noise : INFINITY;
        d.saturated = c.saturated;
        d.saturatedPixels = clipped;
        if (c.saturated) {
            why << "saturated: " << clipped << " of " << d.area
                << " pixels clip; centroid from the unclipped rim";
        }
    }
    d.message = why.str();
    return d;
}

Detection badInput(const std::string& why) {
    Detection d;
    d.status = DetectionStatus::BadInput;
    d.message = why;
    return d;
}

}  // namespace

Detection detectLed(const cv::Mat& offInput, const cv::Mat& onInput, const DetectorSettings& s) {
    if (offInput.empty() || onInput.empty() || offInput.size() != onInput.size() ||
        offInput.type() != onInput.type() || offInput.depth() != CV_8U) {
        return badInput(
            "the off and on frames must be non-empty 8-bit images of one size and type");
    }
    const cv::Mat on = toGrey(onInput);
    return detectIn<uint8_t>(toGrey(offInput), on, on, s);
}

Detection detectLed(const std::vector<cv::Mat>& offExposures,
                    const std::vector<cv::Mat>& onExposures, const DetectorSettings& s) {
    if (offExposures.size() == 1 && onExposures.size() == 1) {
        return detectLed(offExposures.front(), onExposures.front(), s);
    }
    if (offExposures.empty() || onExposures.empty()) {
        return badInput("at least one off and one on exposure are needed");
    }
    const cv::Mat& first = offExposures.front();
    for (const auto* stack : {&offExposures, &onExposures}) {
        for (const cv::Mat& image : *stack) {
            if (image.empty() || image.size() != first.size() || image.type() != first.type() ||
                image.depth() != CV_8U) {
                return badInput(
                    "every exposure must be a non-empty 8-bit image of one size and type");
            }
        }
    }
    const auto average = [](const std::vector<cv::Mat>& stack) {
        cv::Mat sum = cv::Mat::zeros(stack.front().size(), CV_32F);
        for (const cv::Mat& image : stack) {
            cv::accumulate(toGrey(image), sum);
        }
        return cv::Mat(sum / static_cast<double>(stack.size()));
    };
    cv::Mat litPeak = toGrey(onExposures.front()).clone();
    for (const cv::Mat& image : onExposures) {
        cv::max(litPeak, toGrey(image), litPeak);
    }
    return detectIn<float>(average(offExposures), average(onExposures), litPeak, s);
}

}  // namespace rosa::leds
