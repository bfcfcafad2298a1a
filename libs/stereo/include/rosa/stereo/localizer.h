#pragma once
// From a capture set to the rover's position, heading and inclination in the base frame:
// detect each LED in both cameras, triangulate, reject mismatches by the reprojection
// residual, and carry the points through the frame chain at the set's PTU angles.

#include "rosa/calib/calibration.h"
#include "rosa/capture/capture_set.h"
#include "rosa/frames/frames.h"
#include "rosa/leds/detector.h"
#include "rosa/stereo/triangulate.h"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>

namespace rosa::stereo {

struct LocalizerSettings {
    leds::DetectorSettings detector;
    Method method = Method::Refined;
    // A correct match reprojects within a few tenths of a pixel (centroid noise plus
    // calibration error); 2 px rejects a blob that is not the same LED in both images.
    double maxResidualPx = 2.0;
    // Of several consistent candidate pairs, the one nearest the prediction is taken only
    // if it lies within this distance of it and the next is at least `predictionMargin`
    // times farther.
    double predictionGateMm = 400.0;
    double predictionMargin = 2.0;
    // Exposures of each state to average (the first n the set holds); 0: all of them.
    int maxExposures = 0;

    // The thesis's pipeline: plain centroid, no undistortion.
    static LocalizerSettings thesis();
};

struct LedResult {
    bool ok = false;
    std::string error;  // why, when !ok
    leds::Detection left, right;
    Eigen::Vector3d cameraMm = Eigen::Vector3d::Zero();
    Eigen::Vector3d baseMm = Eigen::Vector3d::Zero();
    double residualPx = 0;
    int exposures = 0;  // lit exposures averaged per camera
    // Which rule chose the blobs: "single blob" (one clear blob in each camera),
    // "epipolar" (of the candidates of an ambiguous camera, one pair alone reprojects
    // consistently) or "prediction" (several pairs did; the one nearest the predicted
    // position is clearly nearest). Empty when the LED was not localized.
    std::string chosenBy;
    bool saturated = false;  // the blob clipped in either camera (a quality flag)
};

// Where each LED is expected, in the base frame (from the last fix and the PTU's move).
using Predictions = std::map<rosa::Led, Eigen::Vector3d>;

struct Localization {
    std::map<rosa::Led, LedResult> leds;  // the LEDs the set holds
    bool positionOk = false;              // the middle LED was found
    Eigen::Vector3d roverBaseMm = Eigen::Vector3d::Zero();
    std::optional<frames::Attitude> attitude;  // needs two LEDs of the line
    std::string attitudeFrom;                  // "rear-front", or the pair used
    std::string attitudeError;
};

class Localizer {
  public:
    explicit Localizer(const calib::Calibration& calibration, LocalizerSettings settings = {});

    Localization localize(const capture::CaptureSet& set,
                          const Predictions* predicted = nullptr) const;
    // One LED from the all-off and lit exposures of both cameras; `imageSize` is the whole
    // sensor's (the exposures may be crops of it).
    LedResult localizeLed(const capture::Exposures& leftOff, const capture::Exposures& leftOn,
                          const capture::Exposures& rightOff, const capture::Exposures& rightOn,
                          const frames::PtuAngles& angles, cv::Size imageSize,
                          const Eigen::Vector3d* predictedBaseMm = nullptr) const;

    const Triangulator& triangulator() const { return triangulator_; }
    const frames::LanderFrames& frames() const { return frames_; }

  private:
    leds::Detection detect(const capture::Exposures& off, const capture::Exposures& on,
                           cv::Size imageSize) const;

    // localizeLed() when either camera saw several candidates.
    LedResult choosePair(LedResult r, const frames::PtuAngles& angles,
                         const Eigen::Vector3d* predictedBaseMm) const;

    Triangulator triangulator_;
    frames::LanderFrames frames_;
    LocalizerSettings settings_;
};

// The `rosa localize --json` document (docs/localization.md).
nlohmann::json toJson(const Localization& result);

}  // namespace rosa::stereo
