#pragma once
// Chessboard detection and view coverage for calibration (docs/calibration.md).

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rosa::calibrate {

// Bad input or a calibration that cannot be trusted; the message says what to do.
class CalibrateError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// cols x rows inner corners (OpenCV's pattern size) of squares squareMm wide.
struct BoardSpec {
    int cols = 9;
    int rows = 6;
    double squareMm = 40;
};

// "COLSxROWS", e.g. "9x6"; throws CalibrateError naming the text.
BoardSpec parseBoard(const std::string& text, double squareMm);

// Corner (i, j) at (i * square, j * square, 0), row by row (i fastest).
std::vector<cv::Point3f> boardPoints(const BoardSpec& board);

// findChessboardCornersSB + cornerSubPix. The corners come in boardPoints() order with the
// first corner the one nearer the image's top-left, so that every view of a board held
// within +-45 deg of upright numbers its corners the same way (the 180 deg ambiguity of
// the detector resolved). Empty when no board is found.
std::optional<std::vector<cv::Point2f>> detectBoard(const cv::Mat& grey, const BoardSpec& board);

// Called with (done, total) as a long run proceeds.
using Progress = std::function<void(size_t done, size_t total)>;

// How well a set of views covers what a calibration needs: the image area (a grid of
// cells, the four corners first), the board's tilt about both image axes, and its
// distance (apparent size). The LED Tracker shows it live while views are captured; the
// calibration refuses to run without it.
class Coverage {
  public:
    static constexpr int kGridCols = 6;
    static constexpr int kGridRows = 4;

    // `nominalFocalPx` only serves to estimate the board's tilt (0: 1.2 x image width).
    Coverage(cv::Size imageSize, BoardSpec board, double nominalFocalPx = 0);

    void add(const std::vector<cv::Point2f>& corners);
    size_t views() const { return views_; }
    // Fraction of the grid's cells some corner fell in.
    double areaFraction() const;
    bool cornersCovered() const;
    // Largest tilt seen about the image's vertical (left/right) and horizontal (up/down)
    // axes, degrees.
    double maxTiltAboutVerticalDeg() const { return maxTiltVertical_; }
    double maxTiltAboutHorizontalDeg() const { return maxTiltHorizontal_; }
    // Largest / smallest apparent board size.
    double sizeRatio() const;

    // What to capture next; empty when the views are enough for `minViews`.
    std::vector<std::string> missing(size_t minViews) const;
    nlohmann::json toJson(size_t minViews) const;

  private:
    cv::Size imageSize_;
    BoardSpec board_;
    double focalPx_;
    size_t views_ = 0;
    std::vector<int> cellHits_;
    double maxTiltVertical_ = 0, maxTiltHorizontal_ = 0;
    double minSize_ = 0, maxSize_ = 0;
};

}  // namespace rosa::calibrate
