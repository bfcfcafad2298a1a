#pragma once
// LED detection by background subtraction (thesis section 5.1, and better): the frame
// with the LED lit minus the frame with every LED off, a threshold set from the
// difference image's own noise, connected components, and a centroid.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace rosa::leds {

enum class CentroidMethod {
    PlainMean,          // the thesis: mean of the blob's pixel coordinates
    IntensityWeighted,  // weights = background-corrected difference inside the blob mask
    // Least-squares fit of a symmetric Gaussian plus offset to the background-corrected
    // difference in a window around the blob (not cut at the threshold, so pixels that
    // flicker across it do not move the centre). Unbiased for any symmetric spot.
    GaussianFit,
};

enum class DetectionStatus {
    Ok,
    NoBlob,     // nothing above the threshold
    Ambiguous,  // two or more blobs of comparable signal (see Detection::candidates)
    TooLarge,   // the blob covers more than maxAreaFraction of the image, or the whole
                // frame changed (a light was switched between the frames)
    BadInput,   // frames of different sizes or types, or empty
};

const char* toString(DetectionStatus status);

struct DetectorSettings {
    CentroidMethod method = CentroidMethod::GaussianFit;
    // Threshold = median(difference) + thresholdSigmas * noise, the noise estimated from
    // the median absolute deviation of a sample of the difference image, so that a small
    // change of ambient light (an offset) and sensor noise do not make blobs. Six sigma
    // keeps false pixels below ~1 per 10^9, i.e. none in a 640x480 frame.
    double thresholdSigmas = 6.0;
    // Lower limit of the threshold above the median, in grey levels (for noise-free input).
    double minThreshold = 3.0;
    // A second blob with at least this fraction of the first's signal makes the result
    // Ambiguous.
    double ambiguityRatio = 0.25;
    double maxAreaFraction = 0.02;
    // If the whole difference image moved by more than this (grey levels), the light
    // changed between the frames: TooLarge, not a blob search on a shifted background.
    double maxBackgroundShift = 10.0;
    int saturationLevel = 255;
    // Candidates kept when the result is Ambiguous.
    int maxCandidates = 4;
    // Sampling step (both axes) for the background statistics.
    int statisticsStep = 8;
};

// One blob above the threshold, with its own centroid (by the settings' method).
struct Candidate {
    cv::Point2d centroid{0, 0};
    int area = 0;
    double signal = 0;
    double peak = 0;
    bool saturated = false;
};

struct Detection {
    DetectionStatus status = DetectionStatus::NoBlob;
    cv::Point2d centroid{0, 0};  // valid only when status == Ok
    int area = 0;                // pixels of the chosen blob
    double peak = 0;             // highest background-corrected difference in the blob
    double signal = 0;           // summed background-corrected difference in the blob
    double noise = 0;            // robust sigma of the difference image
    double contrast = 0;         // peak / noise
    double threshold = 0;        // grey levels above the background median
    int blobCount = 0;           // blobs above the threshold
    // The lit frame clips inside the blob. Real LEDs saturate webcams at short range, so
    // this is a quality flag, not a failure: the centroid is then fitted to the unclipped
    // rim only (GaussianFit), or taken over the whole blob (the other methods).
    bool saturated = false;
    int saturatedPixels = 0;  // pixels of the blob at the saturation level
    // Ambiguous: the strongest blobs (at most maxCandidates, strongest first), each with
    // its centroid, for a caller that can tell them apart (both cameras together: the
    // epipolar constraint and a predicted position, rosa::stereo::Localizer).
    std::vector<Candidate> candidates;
    std::string message;  // why, when status != Ok

    bool ok() const { return status == DetectionStatus::Ok; }
};

// `off` and `on`: the same camera's frames with every LED off and with the LED lit; 8-bit
// grey or BGR (converted to grey as the thesis does).
Detection detectLed(const cv::Mat& off, const cv::Mat& on, const DetectorSettings& settings = {});

// The same from several exposures of each state (successive frames of a still scene): each
// stack is averaged before the difference, which divides the sensor noise by the square root
// of the count, and saturation is judged on every single lit exposure (an average of
// clipped frames is still biased). One frame each is exactly the two-frame call.
Detection detectLed(const std::vector<cv::Mat>& offExposures,
                    const std::vector<cv::Mat>& onExposures, const DetectorSettings& settings = {});

}  // namespace rosa::leds
