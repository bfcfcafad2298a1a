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
};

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

    Localization localize(const capture::CaptureSet& set) const;
    // One LED from the all-off and lit exposures of both cameras; `imageSize` is the whole
    // sensor's (the exposures may be crops of it).
    LedResult localizeLed(const capture::Exposures& leftOff, const capture::Exposures& leftOn,
                          const capture::Exposures& rightOff, const capture::Exposures& rightOn,
                          const frames::PtuAngles& angles, cv::Size imageSize) const;

    const Triangulator& triangulator() const { return triangulator_; }
    const frames::LanderFrames& frames() const { return frames_; }

  private:
    leds::Detection detect(const capture::Exposures& off, const capture::Exposures& on,
                           cv::Size imageSize) const;

    Triangulator triangulator_;
    frames::LanderFrames frames_;
    LocalizerSettings settings_;
};

// The `rosa localize --json` document (docs/localization.md).
nlohmann::json toJson(const Localization& result);

}  // namespace rosa::stereo
