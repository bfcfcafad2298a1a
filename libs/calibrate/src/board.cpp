#include "rosa/calibrate/board.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace rosa::calibrate {

BoardSpec parseBoard(const std::string& text, double squareMm) {
    BoardSpec b;
    const auto x = text.find('x');
    try {
        if (x == std::string::npos) {
            throw std::invalid_argument(text);
        }
        size_t used = 0;
        b.cols = std::stoi(text.substr(0, x), &used);
        if (used != x) {
            throw std::invalid_argument(text);
        }
        b.rows = std::stoi(text.substr(x + 1), &used);
        if (used != text.size() - x - 1) {
            throw std::invalid_argument(text);
        }
    } catch (const std::exception&) {
        throw CalibrateError("--board: expected COLSxROWS inner corners such as 9x6, got '" + text +
                             "'");
    }
    if (b.cols < 3 || b.rows < 3 || b.cols > 50 || b.rows > 50) {
        throw CalibrateError("--board: " + text + ": 3 to 50 inner corners each way");
    }
    if (b.cols == b.rows) {
        throw CalibrateError("--board: " + text +
                             ": a square pattern has no orientation; use one with an odd and an "
                             "even count, such as 9x6");
    }
    if (!(squareMm > 0) || !std::isfinite(squareMm)) {
        throw CalibrateError("--square: must be a positive length");
    }
    b.squareMm = squareMm;
    return b;
}

std::vector<cv::Point3f> boardPoints(const BoardSpec& board) {
    std::vector<cv::Point3f> points;
    for (int j = 0; j < board.rows; ++j) {
        for (int i = 0; i < board.cols; ++i) {
            points.emplace_back(static_cast<float>(i * board.squareMm),
                                static_cast<float>(j * board.squareMm), 0.0f);
        }
    }
    return points;
}

const char* toString(Detector detector) {
    return detector == Detector::SectorBased ? "findChessboardCornersSB" : "findChessboardCorners";
}

bool isSymmetric(const BoardSpec& board) {
    return (board.cols + board.rows) % 2 == 0;
}

namespace {

// Corner (i, j) of a cols x rows grid stored row by row.
size_t at(const BoardSpec& b, int i, int j) {
    return static_cast<size_t>(j * b.cols + i);
}

// Mean grey of a small patch around `p` (clamped to the image).
double patchMean(const cv::Mat& grey, cv::Point2f p, int half) {
    const int x0 = std::clamp(static_cast<int>(std::lround(p.x)) - half, 0, grey.cols - 1);
    const int y0 = std::clamp(static_cast<int>(std::lround(p.y)) - half, 0, grey.rows - 1);
    const int x1 = std::clamp(static_cast<int>(std::lround(p.x)) + half, 0, grey.cols - 1);
    const int y1 = std::clamp(static_cast<int>(std::lround(p.y)) + half, 0, grey.rows - 1);
    return cv::mean(grey(cv::Rect(cv::Point(x0, y0), cv::Point(x1 + 1, y1 + 1))))[0];
}

// Mean grey of the interior squares whose colour is that of the square between corners
// (0,0) and (1,1), minus that of the others: negative when corner 0's diagonal is black.
// Each square is sampled in the middle third between its four corners.
double originSquareContrast(const cv::Mat& grey, const std::vector<cv::Point2f>& c,
                            const BoardSpec& b) {
    double sum[2] = {0, 0};
    int count[2] = {0, 0};
    for (int j = 0; j + 1 < b.rows; ++j) {
        for (int i = 0; i + 1 < b.cols; ++i) {
            const cv::Point2f a = c[at(b, i, j)], bb = c[at(b, i + 1, j)], d = c[at(b, i, j + 1)],
                              e = c[at(b, i + 1, j + 1)];
            const cv::Point2f centre = (a + bb + d + e) * 0.25f;
            const double side = std::min(cv::norm(e - a), cv::norm(bb - d)) / std::sqrt(2.0);
            const int half = std::clamp(static_cast<int>(side / 6), 0, 8);
            const int parity = (i + j) % 2;
            sum[parity] += patchMean(grey, centre, half);
            ++count[parity];
        }
    }
    return sum[0] / count[0] - sum[1] / count[1];
}

void flipColumns(std::vector<cv::Point2f>& c, const BoardSpec& b) {
    for (int j = 0; j < b.rows; ++j) {
        std::reverse(c.begin() + static_cast<std::ptrdiff_t>(at(b, 0, j)),
                     c.begin() + static_cast<std::ptrdiff_t>(at(b, 0, j + 1)));
    }
}

}  // namespace

bool canonicalOrder(const cv::Mat& grey, std::vector<cv::Point2f>& corners,
                    const BoardSpec& board) {
    if (corners.size() != static_cast<size_t>(board.cols * board.rows)) {
        throw CalibrateError("canonicalOrder: " + std::to_string(corners.size()) +
                             " corners for a " + std::to_string(board.cols) + "x" +
                             std::to_string(board.rows) + " board");
    }
    // 1. Handedness, from the whole grid (the sum of every cell's cross product).
    double cross = 0;
    for (int j = 0; j + 1 < board.rows; ++j) {
        for (int i = 0; i + 1 < board.cols; ++i) {
            const cv::Point2f u = corners[at(board, i + 1, j)] - corners[at(board, i, j)];
            const cv::Point2f v = corners[at(board, i, j + 1)] - corners[at(board, i, j)];
            cross += static_cast<double>(u.x) * v.y - static_cast<double>(u.y) * v.x;
        }
    }
    if (cross < 0) {
        flipColumns(corners, board);
    }
    // 2. The colour of corner 0's diagonal, when the pattern has one end black and the
    // other white. A contrast of under 8 grey levels between the two colours is no reading.
    if (!isSymmetric(board) && grey.type() == CV_8UC1) {
        const double contrast = originSquareContrast(grey, corners, board);
        if (std::abs(contrast) >= 8) {
            if (contrast > 0) {
                std::reverse(corners.begin(), corners.end());  // 180 deg: the other end
            }
            return true;
        }
    }
    // 3. The end of the diagonal nearer the image's top-left.
    const cv::Point2f& first = corners.front();
    const cv::Point2f& last = corners.back();
    if (first.x + first.y > last.x + last.y) {
        std::reverse(corners.begin(), corners.end());
    }
    return false;
}

std::optional<BoardDetection> findBoard(const cv::Mat& grey, const BoardSpec& board,
                                        Detector detector) {
    if (grey.empty() || grey.type() != CV_8UC1) {
        throw CalibrateError("detectBoard: expected an 8-bit grey image");
    }
    const cv::Size pattern(board.cols, board.rows);
    BoardDetection d;
    d.detector = detector;
    std::vector<cv::Point2f>& corners = d.corners;
    const bool found =
        detector == Detector::SectorBased
            ? cv::findChessboardCornersSB(grey, pattern, corners, cv::CALIB_CB_NORMALIZE_IMAGE)
            : cv::findChessboardCorners(grey, pattern, corners,
                                        cv::CALIB_CB_ADAPTIVE_THRESH |
                                            cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!found || corners.size() != static_cast<size_t>(board.cols * board.rows)) {
        return std::nullopt;
    }
    // cornerSubPix polishes both on the raw image, with a window of a third of a square.
    const double square = cv::norm(corners[1] - corners[0]);
    const int half = std::clamp(static_cast<int>(square / 3), 2, 11);
    cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 60, 1e-3));
    d.orientedByColour = canonicalOrder(grey, corners, board);
    return d;
}

std::optional<BoardDetection> findBoard(const cv::Mat& grey, const BoardSpec& board) {
    return findBoard(grey, board, Detector::SectorBased);
}

std::optional<std::vector<cv::Point2f>> detectBoard(const cv::Mat& grey, const BoardSpec& board) {
    if (auto d = findBoard(grey, board)) {
        return std::move(d->corners);
    }
    return std::nullopt;
}

Coverage::Coverage(cv::Size imageSize, BoardSpec board, double nominalFocalPx)
    : imageSize_(imageSize),
      board_(board),
      focalPx_(nominalFocalPx > 0 ? nominalFocalPx : 1.2 * imageSize.width),
      cellHits_(kGridCols * kGridRows, 0) {}

void Coverage::add(const std::vector<cv::Point2f>& corners) {
    if (corners.size() != static_cast<size_t>(board_.cols * board_.rows)) {
        throw CalibrateError("Coverage::add: corner count does not match the board");
    }
    ++views_;
    for (const auto& c : corners) {
        const int cx =
            std::clamp(static_cast<int>(c.x * kGridCols / imageSize_.width), 0, kGridCols - 1);
        const int cy =
            std::clamp(static_cast<int>(c.y * kGridRows / imageSize_.height), 0, kGridRows - 1);
        ++cellHits_[static_cast<size_t>(cy * kGridCols + cx)];
    }
    // The board's pose through a nominal pinhole: its tilt only needs to be roughly right.
    const cv::Matx33d k(focalPx_, 0, imageSize_.width / 2.0, 0, focalPx_, imageSize_.height / 2.0,
                        0, 0, 1);
    cv::Vec3d rvec, tvec;
    if (cv::solvePnP(boardPoints(board_), corners, k, cv::noArray(), rvec, tvec)) {
        cv::Matx33d r;
        cv::Rodrigues(rvec, r);
        // The board normal in the camera frame: its x part is a turn about the image's
        // vertical axis, its y part a turn about the horizontal axis.
        const cv::Vec3d n(r(0, 2), r(1, 2), r(2, 2));
        const double toDeg = 180.0 / M_PI;
        maxTiltVertical_ =
            std::max(maxTiltVertical_, std::abs(std::atan2(n[0], std::abs(n[2]))) * toDeg);
        maxTiltHorizontal_ =
            std::max(maxTiltHorizontal_, std::abs(std::atan2(n[1], std::abs(n[2]))) * toDeg);
    }
    const double size = cv::norm(corners.back() - corners.front());
    minSize_ = views_ == 1 ? size : std::min(minSize_, size);
    maxSize_ = std::max(maxSize_, size);
}

double Coverage::areaFraction() const {
    const auto hit = std::count_if(cellHits_.begin(), cellHits_.end(), [](int n) { return n > 0; });
    return static_cast<double>(hit) / static_cast<double>(cellHits_.size());
}

bool Coverage::cornersCovered() const {
    const size_t last = static_cast<size_t>(kGridCols - 1);
    const size_t bottom = static_cast<size_t>((kGridRows - 1) * kGridCols);
    return cellHits_[0] > 0 && cellHits_[last] > 0 && cellHits_[bottom] > 0 &&
           cellHits_[bottom + last] > 0;
}

double Coverage::sizeRatio() const {
    return minSize_ > 0 ? maxSize_ / minSize_ : 0.0;
}

std::vector<std::string> Coverage::missing(size_t minViews) const {
    std::vector<std::string> out;
    if (views_ < minViews) {
        out.push_back("capture " + std::to_string(minViews - views_) + " more view(s) (" +
                      std::to_string(views_) + " of at least " + std::to_string(minViews) + ")");
    }
    const size_t last = static_cast<size_t>(kGridCols - 1);
    const size_t bottom = static_cast<size_t>((kGridRows - 1) * kGridCols);
    const std::pair<size_t, const char*> corners[] = {{0, "top-left"},
                                                      {last, "top-right"},
                                                      {bottom, "bottom-left"},
                                                      {bottom + last, "bottom-right"}};
    for (const auto& [cell, name] : corners) {
        if (cellHits_[cell] == 0) {
            out.push_back(std::string("hold the board into the ") + name +
                          " corner of the image (lens distortion is largest there)");
        }
    }
    if (areaFraction() < 0.8) {
        out.push_back("cover more of the image: only " +
                      std::to_string(static_cast<int>(std::lround(areaFraction() * 100))) +
                      " % of it has seen a corner (80 % needed)");
    }
    if (maxTiltVertical_ < 20) {
        out.push_back("add views with the board turned about 30 deg to the left or right");
    }
    if (maxTiltHorizontal_ < 20) {
        out.push_back("add views with the board tipped about 30 deg forwards or backwards");
    }
    if (views_ >= 2 && sizeRatio() < 1.3) {
        out.push_back("vary the distance: add views with the board nearer and farther");
    }
    return out;
}

nlohmann::json Coverage::toJson(size_t minViews) const {
    return {{"views", views_},
            {"area_fraction", areaFraction()},
            {"corners_covered", cornersCovered()},
            {"max_tilt_about_vertical_deg", maxTiltVertical_},
            {"max_tilt_about_horizontal_deg", maxTiltHorizontal_},
            {"size_ratio", sizeRatio()},
            {"missing", missing(minViews)}};
}

}  // namespace rosa::calibrate
