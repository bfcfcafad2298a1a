#pragma once
// OpenCV's own stereo calibration sample (samples/cpp/stereo_calib.cpp, shipped by Debian's
// opencv-doc), as a peer to measure `rosa calibrate stereo` against on the same images: its
// detection (findChessboardCorners at scale 1 then 2, cornerSubPix 11x11) and its
// calibration (initCameraMatrix2D, then one stereoCalibrate of everything with the flags
// the sample uses: FIX_ASPECT_RATIO, ZERO_TANGENT_DIST, USE_INTRINSIC_GUESS,
// SAME_FOCAL_LENGTH, RATIONAL_MODEL, FIX_K3/K4/K5). Used by the real-photograph test and
// bench/calibration_eval; nothing of the suite's own procedure goes through it.

#include "rosa/calibrate/board.h"

#include <optional>
#include <string>
#include <vector>

namespace rosa::calibrate {

// The sample's detection of one image, in the classic detector's own order (the sample
// never reorders); empty when not found.
std::optional<std::vector<cv::Point2f>> sampleDetect(const cv::Mat& grey, const BoardSpec& board);

struct SampleStereo {
    double rmsPx = 0;       // stereoCalibrate's RMS: the figure the sample prints
    double epipolarPx = 0;  // the sample's "average epipolar err" (both directions summed)
    double baseline = 0;    // |T|, unit of board.squareMm
    size_t pairs = 0;
};

// The sample's calibration of the pairs `left[i]`, `right[i]` (corners in boardPoints()'s
// numbering, both of a pair the same way).
SampleStereo sampleStereoCalibrate(const std::vector<std::vector<cv::Point2f>>& left,
                                   const std::vector<std::vector<cv::Point2f>>& right,
                                   cv::Size imageSize, const BoardSpec& board);

}  // namespace rosa::calibrate
