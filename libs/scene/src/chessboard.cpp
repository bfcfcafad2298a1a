#include "rosa/scene/chessboard.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace rosa::scene {

std::vector<Eigen::Vector3d> chessboardCorners(const ChessboardSpec& board) {
    std::vector<Eigen::Vector3d> corners;
    corners.reserve(static_cast<size_t>(board.cols * board.rows));
    for (int j = 0; j < board.rows; ++j) {
        for (int i = 0; i < board.cols; ++i) {
            corners.emplace_back(i * board.squareMm, j * board.squareMm, 0.0);
        }
    }
    return corners;
}

ChessboardRenderer::ChessboardRenderer(const calib::CameraModel& camera, ChessboardRealism realism)
    : camera_(camera), realism_(realism) {
    rays_ = camera_.pixelRays();
}

namespace {

// A square wave of period 2 * square (+1 on even cells) box-filtered over a footprint of
// width w: exact away from the corners, and symmetric about every edge, so the filtered
// image puts each corner where it is.
double filteredSquareWave(double u, double square, double w) {
    const double cell = std::floor(u / square);
    const double inCell = u - cell * square;
    const double edgeDistance = std::min(inCell, square - inCell);
    const double sign = (static_cast<long long>(cell) % 2 == 0) ? 1.0 : -1.0;
    return sign * std::min(1.0, 2.0 * edgeDistance / std::max(w, 1e-9));
}

// Fraction of a footprint of width w inside [lo, hi].
double filteredInside(double u, double lo, double hi, double w) {
    const double d = std::min(u - lo, hi - u);
    return std::clamp(0.5 + d / std::max(w, 1e-9), 0.0, 1.0);
}

}  // namespace

cv::Mat ChessboardRenderer::render(const ChessboardSpec& board,
                                   const Eigen::Isometry3d& boardToCamera, uint64_t seed) const {
    const int width = camera_.imageSize.width;
    const int height = camera_.imageSize.height;
    const Eigen::Matrix3d r = boardToCamera.linear();
    const Eigen::Vector3d t = boardToCamera.translation();
    const Eigen::Vector3d normal = r.col(2);
    const double planeOffset = normal.dot(t);

    // Board coordinates (mm) where each pixel centre's ray meets the board plane; NaN where
    // the ray misses it (behind the camera).
    cv::Mat uv(height, width, CV_64FC2);
    for (int y = 0; y < height; ++y) {
        const auto* ray = rays_.ptr<cv::Vec2d>(y);
        auto* out = uv.ptr<cv::Vec2d>(y);
        for (int x = 0; x < width; ++x) {
            const Eigen::Vector3d dir(ray[x][0], ray[x][1], 1.0);
            const double denom = normal.dot(dir);
            const double s = std::abs(denom) > 1e-12 ? planeOffset / denom : -1;
            if (s <= 0) {
                out[x] = cv::Vec2d(std::nan(""), std::nan(""));
                continue;
            }
            const Eigen::Vector3d q = r.transpose() * (s * dir - t);
            out[x] = cv::Vec2d(q.x(), q.y());
        }
    }

    const double sq = board.squareMm;
    const double border = board.borderSquares * sq;
    const double uSquaresLo = -sq, uSquaresHi = board.cols * sq;
    const double vSquaresLo = -sq, vSquaresHi = board.rows * sq;
    cv::Mat radiance(height, width, CV_64F);
    for (int y = 0; y < height; ++y) {
        const auto* row = uv.ptr<cv::Vec2d>(y);
        const auto* next = uv.ptr<cv::Vec2d>(std::min(y + 1, height - 1));
        auto* out = radiance.ptr<double>(y);
        for (int x = 0; x < width; ++x) {
            const cv::Vec2d p = row[x];
            const cv::Vec2d px = row[std::min(x + 1, width - 1)];
            const cv::Vec2d py = next[x];
            double value = realism_.backgroundDn;
            if (std::isfinite(p[0]) && std::isfinite(px[0]) && std::isfinite(py[0])) {
                // The pixel's footprint on the board, per board axis.
                const double wu = std::abs(px[0] - p[0]) + std::abs(py[0] - p[0]);
                const double wv = std::abs(px[1] - p[1]) + std::abs(py[1] - p[1]);
                const double g = filteredSquareWave(p[0] - uSquaresLo, sq, wu) *
                                 filteredSquareWave(p[1] - vSquaresLo, sq, wv);
                const double squares =
                    realism_.blackDn + (realism_.whiteDn - realism_.blackDn) * (0.5 - 0.5 * g);
                const double inSquares = filteredInside(p[0], uSquaresLo, uSquaresHi, wu) *
                                         filteredInside(p[1], vSquaresLo, vSquaresHi, wv);
                const double boardValue =
                    realism_.whiteDn + inSquares * (squares - realism_.whiteDn);
                const double inBoard =
                    filteredInside(p[0], uSquaresLo - border, uSquaresHi + border, wu) *
                    filteredInside(p[1], vSquaresLo - border, vSquaresHi + border, wv);
                value += inBoard * (boardValue - value);
            }
            // Uneven light: a gradient across the image and vignetting towards the corners.
            const double nx = (x - 0.5 * width) / width, ny = (y - 0.5 * height) / height;
            const double light = (1.0 + realism_.lightGradient * (nx + 0.5 * ny)) *
                                 (1.0 - realism_.vignetting * 2.0 * (nx * nx + ny * ny));
            out[x] = value * light;
        }
    }
    if (realism_.psfSigmaPx > 0) {
        cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), realism_.psfSigmaPx);
    }

    std::mt19937_64 rng(seed ^ 0x5c0ffee5eedULL);
    std::normal_distribution<double> unit(0.0, 1.0);
    cv::Mat image(height, width, CV_8U);
    for (int y = 0; y < height; ++y) {
        const auto* in = radiance.ptr<double>(y);
        auto* out = image.ptr<uint8_t>(y);
        for (int x = 0; x < width; ++x) {
            const double level = std::max(in[x], 0.0);
            const double sigma = std::sqrt(realism_.readNoiseDn * realism_.readNoiseDn +
                                           level / realism_.electronsPerDn);
            out[x] = cv::saturate_cast<uint8_t>(std::lround(level + sigma * unit(rng)));
        }
    }
    return image;
}

std::vector<Eigen::Vector2d> ChessboardRenderer::cornerPixels(
    const ChessboardSpec& board, const Eigen::Isometry3d& boardToCamera) const {
    std::vector<Eigen::Vector2d> pixels;
    for (const auto& corner : chessboardCorners(board)) {
        pixels.push_back(camera_.project(boardToCamera * corner));
    }
    return pixels;
}

}  // namespace rosa::scene

namespace rosa::scene {

Eigen::Isometry3d boardFacing(const calib::CameraModel& camera, const ChessboardSpec& board,
                              const Eigen::Vector2d& pixel, double distanceMm, double yawDeg,
                              double pitchDeg) {
    const Eigen::Vector2d n = camera.undistortToNormalized(pixel);
    const Eigen::Vector3d centreCamera =
        Eigen::Vector3d(n.x(), n.y(), 1.0).normalized() * distanceMm;
    const double toRad = M_PI / 180.0;
    // Board axes along the image's x and y, its normal away from the camera, then turned.
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(yawDeg * toRad, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(pitchDeg * toRad, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = turn;
    const Eigen::Vector3d centreBoard((board.cols - 1) * board.squareMm / 2,
                                      (board.rows - 1) * board.squareMm / 2, 0);
    pose.translation() = centreCamera - turn * centreBoard;
    return pose;
}

bool boardInImage(const calib::CameraModel& camera, const ChessboardSpec& board,
                  const Eigen::Isometry3d& boardToCamera, double marginPx) {
    for (const auto& c : chessboardCorners(board)) {
        const Eigen::Vector3d p = boardToCamera * c;
        if (p.z() < 50) {
            return false;
        }
        const Eigen::Vector2d px = camera.project(p);
        if (px.x() < marginPx || px.y() < marginPx || px.x() > camera.imageSize.width - marginPx ||
            px.y() > camera.imageSize.height - marginPx) {
            return false;
        }
    }
    return true;
}

std::vector<Eigen::Isometry3d> calibrationPoses(const calib::CameraModel& camera,
                                                const ChessboardSpec& board, int count,
                                                uint64_t seed, double nearMm, double farMm) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double w = camera.imageSize.width, h = camera.imageSize.height;
    // Image positions for the board's centre: the four corners and edges first, then the
    // middle; the board is pushed out until it nearly touches the image edge.
    const Eigen::Vector2d targets[] = {{0.2, 0.2}, {0.8, 0.8}, {0.8, 0.2}, {0.2, 0.8}, {0.5, 0.5},
                                       {0.5, 0.2}, {0.5, 0.8}, {0.2, 0.5}, {0.8, 0.5}};
    std::vector<Eigen::Isometry3d> poses;
    for (int i = 0, attempts = 0; static_cast<int>(poses.size()) < count && attempts < 100 * count;
         ++attempts) {
        const Eigen::Vector2d& t = targets[static_cast<size_t>(i) % std::size(targets)];
        const double distance = nearMm + (farMm - nearMm) * unit(rng);
        // Alternate the turn between the axes so both tilts are well represented.
        const double strong = (unit(rng) < 0.5 ? -1 : 1) * (20 + 15 * unit(rng));
        const double weak = (unit(rng) - 0.5) * 20;
        const bool yaw = (i % 2) == 0;
        const Eigen::Vector2d jitter((unit(rng) - 0.5) * 0.08, (unit(rng) - 0.5) * 0.08);
        const Eigen::Vector2d pixel((t.x() + jitter.x()) * w, (t.y() + jitter.y()) * h);
        Eigen::Isometry3d pose =
            boardFacing(camera, board, pixel, distance, yaw ? strong : weak, yaw ? weak : strong);
        if (!boardInImage(camera, board, pose)) {
            // Pull it back towards the middle of the image until it fits.
            bool fitted = false;
            for (double k = 0.9; k > 0.0 && !fitted; k -= 0.1) {
                const Eigen::Vector2d p =
                    Eigen::Vector2d(w / 2, h / 2) + k * (pixel - Eigen::Vector2d(w / 2, h / 2));
                pose = boardFacing(camera, board, p, distance, yaw ? strong : weak,
                                   yaw ? weak : strong);
                fitted = boardInImage(camera, board, pose);
            }
            if (!fitted) {
                continue;
            }
        }
        poses.push_back(pose);
        ++i;
    }
    return poses;
}

}  // namespace rosa::scene
