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

// The two OpenCV chessboard detectors. They number the same board's corners differently
// (on OpenCV's own stereo sample, findChessboardCornersSB starts at the corner where
// findChessboardCorners ends), which is why every detection goes through canonicalOrder().
enum class Detector { SectorBased, Classic };
const char* toString(Detector detector);

// True when the board's colouring looks the same turned 180 deg about its centre:
// cols + rows even (8x6, 9x7). A board with an odd sum (9x6: 10 x 7 squares) is not: the
// square at one end of its diagonal is black and at the other white.
bool isSymmetric(const BoardSpec& board);

// Puts corners found by either detector (cols x rows, row by row) into the canonical
// order of boardPoints():
//  1. handedness: the rows run so that (row direction) x (column direction) points into
//     the image (x right, y down: clockwise), as for a board seen from its printed side;
//  2. an asymmetric board (isSymmetric false): corner 0 is the end of the diagonal whose
//     squares are black (the renderer's and OpenCV's pattern.png's origin), read from the
//     mean grey of the board's two square colours. That is a property of the board, so
//     both cameras and every orientation (upright, on its side, upside down) agree;
//  3. a symmetric board, or one whose two colours differ by under 8 grey levels: corner 0
//     is the end of the diagonal nearer the image's top-left (x + y smaller), which agrees
//     between two side-by-side cameras only while the board is within +-45 deg of upright;
//     the stereo step then makes each pair agree (orientPairs() in calibrate.h).
// Returns true when the colours decided (2), false for the image rule (3). Throws
// CalibrateError on a corner count that does not match the board.
bool canonicalOrder(const cv::Mat& grey, std::vector<cv::Point2f>& corners, const BoardSpec& board);

struct BoardDetection {
    std::vector<cv::Point2f> corners;  // canonicalOrder()
    Detector detector = Detector::SectorBased;
    bool orientedByColour = false;  // canonicalOrder()'s answer
};

// One detector, cornerSubPix, then canonicalOrder(). Empty when it finds no board.
std::optional<BoardDetection> findBoard(const cv::Mat& grey, const BoardSpec& board,
                                        Detector detector);
// The sector-based detector: accurate, and fast to give up on a partial board. The
// classic one is no fallback: on a board partly outside the image it takes seconds to give
// up (65 s for the 18 partial views of a rendered session, against 12 s for the sector
// detector on all 68), and canonicalOrder() makes its corners the same anyway. Empty when
// no board is found.
std::optional<BoardDetection> findBoard(const cv::Mat& grey, const BoardSpec& board);
// findBoard()'s corners only.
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
