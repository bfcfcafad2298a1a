#pragma once
// The thesis set-up's calibration (data/calib/thesis-lander.yaml), loaded once per test
// program. Header-only, for tests that link rosa::calib.

#include "rosa/calib/calibration.h"
#include "rosa/testing/paths.h"

#include <filesystem>

namespace rosa::testing {

inline std::filesystem::path thesisCalibrationFile() {
    return sourceDir() / "data/calib/thesis-lander.yaml";
}

inline const calib::Calibration& thesisCalibration() {
    static const calib::Calibration calibration = calib::loadCalibration(thesisCalibrationFile());
    return calibration;
}

}  // namespace rosa::testing
