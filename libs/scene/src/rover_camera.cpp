#include "rosa/scene/rover_camera.h"

#include "rosa/scene/ground.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace rosa::scene {
namespace {

constexpr double kTwoPi = 2 * M_PI;

// sin() by table: the ground texture is evaluated for every pixel of every frame.
class SinTable {
  public:
    static constexpr int kSize = 4096;
    SinTable() {
        for (int i = 0; i < kSize; ++i)
            table_[static_cast<std::size_t>(i)] = static_cast<float>(std::sin(kTwoPi * i / kSize));
    }
    float operator()(double radians) const {
        // A large multiple of the table size keeps the index positive for any site angle.
        const auto index = static_cast<long long>(radians * (kSize / kTwoPi) + (1LL << 30));
        return table_[static_cast<std::size_t>(index & (kSize - 1))];
    }

  private:
    std::array<float, kSize> table_{};
};

const SinTable& sinTable() {
    static const SinTable table;
    return table;
}

// Value noise on a fixed lattice: the gravel the lander cameras are too far to resolve.
class Lattice {
  public:
    static constexpr int kSize = 256;
    Lattice() {
        std::mt19937 random(20090601);
        std::uniform_real_distribution<float> value(-1.0f, 1.0f);
        for (float& v : values_)
            v = value(random);
    }
    float operator()(double x, double y) const {
        const auto ix = static_cast<long long>(x + (1LL << 30)) - (1LL << 30);
        const auto iy = static_cast<long long>(y + (1LL << 30)) - (1LL << 30);
        const auto fx = static_cast<float>(x - static_cast<double>(ix));
        const auto fy = static_cast<float>(y - static_cast<double>(iy));
        const float a = at(ix, iy), b = at(ix + 1, iy), c = at(ix, iy + 1), d = at(ix + 1, iy + 1);
        return (a + (b - a) * fx) * (1 - fy) + (c + (d - c) * fx) * fy;
    }

  private:
    float at(long long x, long long y) const {
        return values_[static_cast<std::size_t>((x & (kSize - 1)) * kSize + (y & (kSize - 1)))];
    }
    std::array<float, kSize * kSize> values_{};
};

const Lattice& lattice() {
    static const Lattice l;
    return l;
}

// The lander, site frame: boxes by centre and half sizes (mm), with their colour (BGR).
struct Box {
    cv::Vec3d centre;
    cv::Vec3d half;
    cv::Vec3d colour;
};

std::vector<Box> landerBoxes() {
    std::vector<Box> boxes;
    // The mast: from the ground to the PTU, whose rotation centre is 1511 mm up
    // (data/calib/thesis-lander.yaml, T3).
    boxes.push_back({{0, 0, 760}, {35, 35, 760}, {150, 150, 155}});
    // The PTU and the camera bar (cameras 400 mm apart, looking along -X at pan 0).
    boxes.push_back({{0, 0, 1490}, {50, 50, 40}, {60, 60, 60}});
    boxes.push_back({{0, 0, 1560}, {30, 260, 18}, {50, 50, 55}});
    for (double y : {-200.0, 200.0}) {
        boxes.push_back({{-35, y, 1600}, {45, 35, 30}, {25, 25, 25}});
    }
    // The deck behind the mast, gold foil, on four legs with pads.
    boxes.push_back({{650, 0, 560}, {550, 550, 90}, {40, 160, 205}});
    for (double x : {180.0, 1120.0}) {
        for (double y : {-520.0, 520.0}) {
            boxes.push_back({{x, y, 240}, {25, 25, 240}, {170, 170, 175}});
            boxes.push_back({{x, y, 12}, {80, 80, 12}, {150, 150, 150}});
        }
    }
    return boxes;
}

}  // namespace

RoverCameraRenderer::RoverCameraRenderer(RoverCameraOptions options) : options_(options) {
    if (options_.width < 16 || options_.width > 4096 || options_.height < 16 ||
        options_.height > 4096) {
        throw std::invalid_argument(
            "rover camera: image size must be 16..4096 pixels a side, not " +
            std::to_string(options_.width) + "x" + std::to_string(options_.height));
    }
    if (!(options_.horizontalFovDeg >= 10 && options_.horizontalFovDeg <= 150)) {
        throw std::invalid_argument("rover camera: field of view must be 10..150 degrees");
    }
    fx_ = options_.width / 2.0 / std::tan(options_.horizontalFovDeg * M_PI / 360);
    const double tilt = options_.tiltDownDeg * M_PI / 180;
    const double cx = (options_.width - 1) / 2.0, cy = (options_.height - 1) / 2.0;
    // The ground and sky are shaded at half resolution and scaled up: the texture is
    // smooth at that scale, and it makes the frame four times cheaper. The lander's edges
    // and the noise are drawn at full resolution.
    const int shadedWidth = (options_.width + 1) / 2, shadedHeight = (options_.height + 1) / 2;
    const double toFullX = static_cast<double>(options_.width) / shadedWidth;
    const double toFullY = static_cast<double>(options_.height) / shadedHeight;
    rays_.create(shadedHeight, shadedWidth, CV_32FC4);
    sky_.create(shadedHeight, shadedWidth, CV_8UC3);
    const cv::Vec3d horizon(150, 178, 212), zenith(105, 132, 170), haze(128, 160, 196);
    for (int v = 0; v < shadedHeight; ++v) {
        auto* ray = rays_.ptr<cv::Vec4f>(v);
        auto* sky = sky_.ptr<cv::Vec3b>(v);
        for (int u = 0; u < shadedWidth; ++u) {
            // Camera: x right, y down, z forward, tilted down about x. Rover frame:
            // forward, left, up. (u, v) is the centre of a block of full-size pixels.
            const double x = ((u + 0.5) * toFullX - 0.5 - cx) / fx_;
            const double y = ((v + 0.5) * toFullY - 0.5 - cy) / fx_;
            const double forward = std::cos(tilt) - y * std::sin(tilt);
            const double left = -x;
            const double up = -std::sin(tilt) - y * std::cos(tilt);
            const double norm = std::sqrt(forward * forward + left * left + up * up);
            const double elevation = std::asin(up / norm);
            cv::Vec4f r(0, 0, 0, -1);  // w < 0: sky
            if (up < -1e-6) {
                const double t = options_.heightMm / -up;
                const double range = t * std::hypot(forward, left);
                if (range < kGroundHazeMm) {
                    r = cv::Vec4f(static_cast<float>(options_.forwardOffsetMm + t * forward),
                                  static_cast<float>(t * left), static_cast<float>(range),
                                  static_cast<float>(std::min(1.0, range / 25000)));
                }
            }
            ray[u] = r;
            // Sky from the horizon's haze up; the ground's haze colour where it fades.
            const double k = std::clamp(elevation / (M_PI / 4), 0.0, 1.0);
            const cv::Vec3d colour = up < -1e-6 ? haze : horizon * (1 - k) + zenith * k;
            sky[u] =
                cv::Vec3b(cv::saturate_cast<uchar>(colour[0]), cv::saturate_cast<uchar>(colour[1]),
                          cv::saturate_cast<uchar>(colour[2]));
        }
    }
    // Sensor noise: a fixed field of triangular noise, a little wider than the image, that
    // each frame takes at an offset drawn from its seed (adding and subtracting its two
    // halves saturates as a sensor clips).
    std::mt19937 random(42);
    std::uniform_int_distribution<int> uniform(0, 255);
    const int noiseWidth = options_.width + kNoiseMargin,
              noiseHeight = options_.height + kNoiseMargin;
    noiseUp_.create(noiseHeight, noiseWidth, CV_8UC3);
    noiseDown_.create(noiseHeight, noiseWidth, CV_8UC3);
    const double scale = options_.noiseDn / 128.0;
    for (int v = 0; v < noiseHeight; ++v) {
        for (int u = 0; u < noiseWidth; ++u) {
            const int n =
                static_cast<int>(std::lround((uniform(random) + uniform(random) - 255) * scale));
            const auto up = cv::saturate_cast<uchar>(std::max(n, 0));
            const auto down = cv::saturate_cast<uchar>(std::max(-n, 0));
            noiseUp_.at<cv::Vec3b>(v, u) = cv::Vec3b(up, up, up);
            noiseDown_.at<cv::Vec3b>(v, u) = cv::Vec3b(down, down, down);
        }
    }
}

cv::Mat RoverCameraRenderer::render(const RoverCameraPose& pose, std::uint64_t noiseSeed) const {
    cv::Mat shaded = sky_.clone();
    const double heading = pose.headingDeg * M_PI / 180;
    const double c = std::cos(heading), s = std::sin(heading);
    const Lattice& gravel = lattice();
    const SinTable& sines = sinTable();
    // Regolith's colour (BGR) per grey level of the lander cameras' ground.
    constexpr float kB = 0.55f, kG = 0.78f, kR = 1.0f;
    constexpr float kMean = 150, kContrast = 0.25f;
    const cv::Vec3b haze = sky_.at<cv::Vec3b>(sky_.rows - 1, 0);
    for (int v = 0; v < shaded.rows; ++v) {
        const auto* ray = rays_.ptr<cv::Vec4f>(v);
        auto* out = shaded.ptr<cv::Vec3b>(v);
        for (int u = 0; u < shaded.cols; ++u) {
            const cv::Vec4f& r = ray[u];
            if (r[3] < 0)
                continue;
            const double gx = pose.xMm + r[0] * c - r[1] * s;
            const double gy = pose.yMm + r[0] * s + r[1] * c;
            const float range = r[2];
            // The lander cameras' ground (rosa/scene/ground.h), its sines by table.
            float level = groundLevel(kMean, kContrast, groundTexture(gx, gy, sines));
            // Gravel: 40 mm and 160 mm grains, faded out where a pixel covers several.
            const float fine = std::max(0.0f, 1 - range / 2500);
            const float coarse = std::max(0.0f, 1 - range / 9000);
            if (coarse > 0) {
                float g = 0.6f * coarse * gravel(gx / 160, gy / 160);
                if (fine > 0)
                    g += 0.4f * fine * gravel(gx / 40 + 97, gy / 40 + 31);
                level *= 1 + 0.3f * g;
            }
            const float h = r[3];
            out[u] = cv::Vec3b(cv::saturate_cast<uchar>(level * kB * (1 - h) + haze[0] * h),
                               cv::saturate_cast<uchar>(level * kG * (1 - h) + haze[1] * h),
                               cv::saturate_cast<uchar>(level * kR * (1 - h) + haze[2] * h));
        }
    }
    cv::Mat image;
    cv::resize(shaded, image, cv::Size(options_.width, options_.height), 0, 0, cv::INTER_LINEAR);
    drawLander(image, pose);
    if (options_.noiseDn > 0) {
        const std::uint64_t mixed = noiseSeed * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL;
        const int du = static_cast<int>((mixed >> 17) % kNoiseMargin);
        const int dv = static_cast<int>((mixed >> 41) % kNoiseMargin);
        const cv::Rect window(du, dv, options_.width, options_.height);
        cv::add(image, noiseUp_(window), image);
        cv::subtract(image, noiseDown_(window), image);
    }
    return image;
}

void RoverCameraRenderer::drawLander(cv::Mat& image, const RoverCameraPose& pose) const {
    const double heading = pose.headingDeg * M_PI / 180;
    const double tilt = options_.tiltDownDeg * M_PI / 180;
    const cv::Vec3d f(std::cos(heading), std::sin(heading), 0),
        l(-std::sin(heading), std::cos(heading), 0), up(0, 0, 1);
    const cv::Vec3d eye =
        cv::Vec3d(pose.xMm, pose.yMm, options_.heightMm) + options_.forwardOffsetMm * f;
    const cv::Vec3d right = -l;
    const cv::Vec3d forward = std::cos(tilt) * f - std::sin(tilt) * up;
    const cv::Vec3d down = -(std::sin(tilt) * f + std::cos(tilt) * up);
    const double cx = (options_.width - 1) / 2.0, cy = (options_.height - 1) / 2.0;
    const cv::Vec3d sun = cv::normalize(cv::Vec3d(0.4, 0.3, 0.85));
    constexpr double kNearMm = 20;
    constexpr int kShift = 4;  // sub-pixel vertices

    std::vector<Box> boxes = landerBoxes();
    std::sort(boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
        return cv::norm(a.centre - eye) > cv::norm(b.centre - eye);  // far first
    });
    for (const Box& box : boxes) {
        for (int axis = 0; axis < 3; ++axis) {
            for (int sign : {-1, 1}) {
                cv::Vec3d normal(0, 0, 0);
                normal[axis] = sign;
                cv::Vec3d faceCentre = box.centre;
                faceCentre[axis] += sign * box.half[axis];
                if ((eye - faceCentre).dot(normal) <= 0)
                    continue;  // facing away
                const int a = (axis + 1) % 3, b = (axis + 2) % 3;
                std::vector<cv::Vec3d> corners;
                for (auto [da, db] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
                    cv::Vec3d p = faceCentre;
                    p[a] += da * box.half[a];
                    p[b] += db * box.half[b];
                    const cv::Vec3d rel = p - eye;
                    corners.emplace_back(rel.dot(right), rel.dot(down), rel.dot(forward));
                }
                // Clip against the near plane (one Sutherland-Hodgman pass).
                std::vector<cv::Vec3d> clipped;
                for (std::size_t i = 0; i < corners.size(); ++i) {
                    const cv::Vec3d& p = corners[i];
                    const cv::Vec3d& q = corners[(i + 1) % corners.size()];
                    if (p[2] >= kNearMm)
                        clipped.push_back(p);
                    if ((p[2] >= kNearMm) != (q[2] >= kNearMm)) {
                        const double t = (kNearMm - p[2]) / (q[2] - p[2]);
                        clipped.push_back(p + t * (q - p));
                    }
                }
                if (clipped.size() < 3)
                    continue;
                std::vector<cv::Point> polygon;
                for (const cv::Vec3d& p : clipped) {
                    const double u = cx + fx_ * p[0] / p[2], v = cy + fx_ * p[1] / p[2];
                    // Keep far-off vertices in int range; fillConvexPoly clips the rest.
                    polygon.emplace_back(
                        static_cast<int>(std::lround(std::clamp(u, -1e5, 1e5) * (1 << kShift))),
                        static_cast<int>(std::lround(std::clamp(v, -1e5, 1e5) * (1 << kShift))));
                }
                const double shade = 0.45 + 0.55 * std::max(0.0, normal.dot(sun));
                const cv::Scalar colour(box.colour[0] * shade, box.colour[1] * shade,
                                        box.colour[2] * shade);
                cv::fillConvexPoly(image, polygon, colour, cv::LINE_AA, kShift);
            }
        }
    }
}

}  // namespace rosa::scene
