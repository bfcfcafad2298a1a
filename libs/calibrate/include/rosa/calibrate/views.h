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

// A calibration capture session, camera-agnostic: the caller (the LED Tracker, the command
// line) hands it each moment's two images and PTU angles; it detects the board, keeps each
// camera's Coverage, and writes the view as `folder/view-NNN` (a capture set). What it
// returns is what to show live.
class CaptureSession {
  public:
    CaptureSession(std::filesystem::path folder, BoardSpec board, cv::Size imageSize);

    struct Added {
        std::filesystem::path dir;
        bool leftFound = false, rightFound = false;
    };
    // Writes the view even when no board is found (it is listed, not dropped).
    Added add(const cv::Mat& left, const cv::Mat& right, const frames::PtuAngles& angles);

    const Coverage& leftCoverage() const { return left_; }
    const Coverage& rightCoverage() const { return right_; }
    // {"views", "left": Coverage json, "right": ..., "not_found": [...]}
    nlohmann::json status(size_t minViews = 10) const;

  private:
    std::filesystem::path folder_;
    BoardSpec board_;
    Coverage left_, right_;
    size_t views_ = 0;
    std::vector<std::string> notFound_;
};

}  // namespace rosa::calibrate
