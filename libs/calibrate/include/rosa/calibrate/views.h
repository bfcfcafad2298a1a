#pragma once
// Calibration views in the capture-set format (docs/capture-format.md, docs/calibration.md):
// one folder per moment, a left and a right frame with no LED lit, the PTU's angles in the
// manifest, and in the manifest's truth `"purpose": "calibration-view"` (plus what a
// simulator knew).

#include "rosa/calibrate/calibrate.h"
#include "rosa/frames/frames.h"

#include <filesystem>

namespace rosa::calibrate {

struct CalibrationView {
    frames::PtuAngles angles;
    cv::Mat left, right;  // 8-bit grey; either may be empty (that camera not captured)
    nlohmann::json truth = nlohmann::json::object();
};

// Writes the view into `dir` (new or empty; never overwrites). Throws CalibrateError.
void writeCalibrationView(const std::filesystem::path& dir, const CalibrationView& view);
// Throws CalibrateError naming the folder.
CalibrationView readCalibrationView(const std::filesystem::path& dir);

// Reads each folder and detects the board in both images.
std::vector<PtuView> detectPtuViews(const std::vector<std::filesystem::path>& dirs,
                                    const BoardSpec& board, const Progress& progress = {});

}  // namespace rosa::calibrate
