#include "rosa/scene/renderer.h"

#include "rosa/scene/ground.h"

#include "splitmix.h"

#include <mutex>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace rosa::scene {

using capture::Camera;
using rosa::Led;

Eigen::Vector3d ledPositionBase(const RoverPose& pose, Led led) {
    const double heading = frames::degToRad(pose.headingDeg);
    const double incline = frames::degToRad(pose.inclinationDeg);
    const Eigen::Vector3d forward(std::cos(heading) * std::cos(incline),
                                  std::sin(heading) * std::cos(incline), std::sin(incline));
    return Eigen::Vector3d(pose.xMm, pose.yMm, pose.ledHeightMm) + rosa::ledOffsetMm(led) * forward;
}

namespace {

const calib::CameraModel& model(const calib::Calibration& c, Camera camera) {
    return camera == Camera::Left ? c.left : c.right;
}

}  // namespace

Renderer::Renderer(const calib::Calibration& calibration, Realism realism)
    : calibration_(calibration), realism_(realism), frames_(calibration.lander) {
    for (Camera camera : {Camera::Left, Camera::Right}) {
        rays_[camera == Camera::Left ? 0 : 1] = model(calibration_, camera).pixelRays();
    }
}

Renderer::Renderer(const calib::Calibration& calibration, Realism realism, AsBuilt asBuilt)
    : Renderer(calibration, realism) {
    for (double g : asBuilt.gain) {
        if (!(g > 0 && g < 10))
            throw std::invalid_argument("renderer: a camera gain must be in (0, 10)");
    }
    asBuilt_ = asBuilt;
}

Eigen::Vector3d Renderer::ledBase(const RoverPose& pose, Led led) const {
    const Eigen::Vector3d nominal = ledPositionBase(pose, led);
    if (!asBuilt_) {
        return nominal;
    }
    // The offset is in the rover frame (forward, left, up): heading about Z, then the
    // inclination about the rover's left axis.
    const double heading = frames::degToRad(pose.headingDeg);
    const double incline = frames::degToRad(pose.inclinationDeg);
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-incline, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    return nominal + r * asBuilt_->ledOffsetMm[static_cast<std::size_t>(led)];
}

Eigen::Isometry3d Renderer::cameraToBase(Camera camera, const frames::PtuAngles& angles) const {
    Eigen::Isometry3d leftToBase = frames_.leftCameraToBase(angles);
    if (asBuilt_ && !asBuilt_->tiltAxisOffsetMm.isZero()) {
        // The tilt axis passes through d (panned frame) rather than through the pan axis's
        // centre: P_init = Rz(pan) (Ry(tilt) (P_moved - d) + d).
        const Eigen::Vector3d& d = asBuilt_->tiltAxisOffsetMm;
        Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
        tilt.linear() = frames::ptuRotation(0, angles.tiltDeg);
        tilt.translation() = d - tilt.linear() * d;
        Eigen::Isometry3d pan = Eigen::Isometry3d::Identity();
        pan.linear() = frames::ptuRotation(calibration_.lander.panSign * angles.panDeg, 0);
        leftToBase = frames_.ptuToBase() * pan * tilt * frames_.ptuToLeftCamera().inverse();
    }
    if (camera == Camera::Left) {
        return leftToBase;
    }
    Eigen::Isometry3d leftToRight = Eigen::Isometry3d::Identity();
    leftToRight.linear() = calibration_.stereo.R;
    leftToRight.translation() = calibration_.stereo.T;
    return leftToBase * leftToRight.inverse();
}

LedTruth Renderer::truth(Camera camera, const frames::PtuAngles& angles, const RoverPose& pose,
                         Led led) const {
    LedTruth t;
    const auto& m = model(calibration_, camera);
    t.cameraMm = cameraToBase(camera, angles).inverse() * ledBase(pose, led);
    if (!(t.cameraMm.z() > 10)) {
        return t;
    }
    t.pixel = m.project(t.cameraMm);
    t.diameterPx = realism_.ledDiameterMm * 0.5 * (m.fx + m.fy) / t.cameraMm.norm();
    t.visible = t.pixel.x() >= 0 && t.pixel.y() >= 0 && t.pixel.x() <= m.imageSize.width - 1 &&
                t.pixel.y() <= m.imageSize.height - 1;
    return t;
}

double Renderer::brightnessForPeak(double rangeMm, double peakDn) const {
    // Centre of a uniform disc of radius r blurred by a Gaussian of sigma s:
    // L * (1 - exp(-r^2 / 2 s^2)).
    const auto& m = calibration_.left;
    const double r = realism_.ledDiameterMm / 2 * 0.5 * (m.fx + m.fy) / rangeMm;
    const double s = realism_.psfSigmaPx;
    const double fraction = 1 - std::exp(-r * r / (2 * s * s));
    return std::min(1.0, peakDn / (realism_.ledFullRadianceDn * fraction));
}

cv::Mat Renderer::renderGround(Camera camera, const frames::PtuAngles& angles) const {
    const cv::Mat& rays = rays_[camera == Camera::Left ? 0 : 1];
    const Eigen::Isometry3d toBase = cameraToBase(camera, angles);
    const Eigen::Matrix3d r = toBase.linear();
    const Eigen::Vector3d o = toBase.translation();
    cv::Mat ground(rays.size(), CV_32F);
    for (int v = 0; v < rays.rows; ++v) {
        const auto* ray = rays.ptr<cv::Vec2d>(v);
        auto* out = ground.ptr<float>(v);
        for (int u = 0; u < rays.cols; ++u) {
            const Eigen::Vector3d d = r * Eigen::Vector3d(ray[u][0], ray[u][1], 1.0);
            const double t = d.z() < -1e-6 ? -o.z() / d.z() : -1;
            double level;
            if (t > 0 && t * d.norm() < kGroundHazeMm) {
                const Eigen::Vector3d g = o + t * d;
                level = groundLevel(realism_.groundMeanDn, realism_.groundContrast,
                                    groundTexture(g.x(), g.y()));
            } else {
                level = realism_.backgroundDn * (1 + 0.1 * (v - rays.rows / 2.0) / rays.rows);
            }
            out[u] = static_cast<float>(level);
        }
    }
    return ground;
}

void Renderer::addLed(cv::Mat& radiance, const LedTruth& t, double radianceDn) const {
    const int s = std::max(1, realism_.supersample);
    const double sigma = realism_.psfSigmaPx;
    const double radius = t.diameterPx / 2;
    const int half = static_cast<int>(std::ceil(radius + 4 * sigma + 1));
    const int x0 = static_cast<int>(std::lround(t.pixel.x())) - half;
    const int y0 = static_cast<int>(std::lround(t.pixel.y())) - half;
    const int n = 2 * half + 1;
    cv::Mat sub(n * s, n * s, CV_32F, cv::Scalar(0));
    // Sub-pixel (i, j) has its centre at x0 - 0.5 + (i + 0.5) / s in image pixels.
    const double cu = (t.pixel.x() - x0 + 0.5) * s - 0.5;
    const double cv_ = (t.pixel.y() - y0 + 0.5) * s - 0.5;
    const double rs = radius * s;
    if (M_PI * rs * rs >= 30) {
        for (int j = 0; j < sub.rows; ++j) {
            auto* row = sub.ptr<float>(j);
            for (int i = 0; i < sub.cols; ++i) {
                const double dx = i - cu, dy = j - cv_;
                if (dx * dx + dy * dy <= rs * rs) {
                    row[i] = static_cast<float>(radianceDn);
                }
            }
        }
    } else {
        // Too small to sample: the disc's flux as a point, split bilinearly.
        const double flux = radianceDn * M_PI * rs * rs;  // in sub-pixel units
        const int i0 = static_cast<int>(std::floor(cu)), j0 = static_cast<int>(std::floor(cv_));
        const double fx = cu - i0, fy = cv_ - j0;
        sub.at<float>(j0, i0) += static_cast<float>(flux * (1 - fx) * (1 - fy));
        sub.at<float>(j0, i0 + 1) += static_cast<float>(flux * fx * (1 - fy));
        sub.at<float>(j0 + 1, i0) += static_cast<float>(flux * (1 - fx) * fy);
        sub.at<float>(j0 + 1, i0 + 1) += static_cast<float>(flux * fx * fy);
    }
    if (sigma > 0) {
        cv::GaussianBlur(sub, sub, cv::Size(0, 0), sigma * s, sigma * s, cv::BORDER_CONSTANT);
    }
    cv::Mat spot;
    cv::resize(sub, spot, cv::Size(n, n), 0, 0, cv::INTER_AREA);
    const cv::Rect window = cv::Rect(x0, y0, n, n) & cv::Rect(0, 0, radiance.cols, radiance.rows);
    if (window.area() > 0) {
        radiance(window) += spot(window - cv::Point(x0, y0));
    }
}

cv::Mat Renderer::render(Camera camera, const frames::PtuAngles& angles, const RoverPose& pose,
                         const LedStates& leds, uint64_t noiseSeed) const {
    // The ground depends only on the camera and the PTU angles, which stay put while the
    // tracker takes a stop's frames: computed once for them (a live camera renders 15-30
    // frames a second).
    cv::Mat ground;
    {
        std::lock_guard<std::mutex> lock(groundCache_.mutex);
        GroundCache::Entry& cache = groundCache_.entries[camera == Camera::Left ? 0 : 1];
        if (cache.ground.empty() || cache.angles.panDeg != angles.panDeg ||
            cache.angles.tiltDeg != angles.tiltDeg) {
            cache.ground = renderGround(camera, angles);
            cache.angles = angles;
        }
        ground = cache.ground;
    }
    return renderOver(ground, camera, angles, pose, leds, noiseSeed);
}

cv::Mat Renderer::renderOver(const cv::Mat& ground, Camera camera, const frames::PtuAngles& angles,
                             const RoverPose& pose, const LedStates& leds,
                             uint64_t noiseSeed) const {
    std::mt19937_64 rng(noiseSeed);
    std::normal_distribution<double> normal(0.0, 1.0);
    // This frame's ambient light: a gain and a gentle left-right gradient.
    const double gain = 1 + realism_.ambientChange * normal(rng);
    const double slope = 0.5 * realism_.ambientChange * normal(rng);
    cv::Mat radiance = ground.clone();
    for (int v = 0; v < radiance.rows; ++v) {
        auto* row = radiance.ptr<float>(v);
        for (int u = 0; u < radiance.cols; ++u) {
            row[u] *= static_cast<float>(gain + slope * (u - radiance.cols / 2.0) / radiance.cols);
        }
    }
    for (const auto& [led, state] : leds) {
        if (!state.lit || state.brightness <= 0) {
            continue;
        }
        const LedTruth t = truth(camera, angles, pose, led);
        if (t.cameraMm.z() > 10) {
            addLed(radiance, t, realism_.ledFullRadianceDn * std::min(1.0, state.brightness));
        }
    }
    cv::Mat image(radiance.size(), CV_8U);
    if (asBuilt_) {
        // A field camera: its own gain on the signal (the shot noise's variance grows with
        // it) and its own read noise.
        const double g = asBuilt_->gain[camera == Camera::Left ? 0 : 1];
        const double read =
            asBuilt_->readNoiseDn >= 0 ? asBuilt_->readNoiseDn : realism_.readNoiseDn;
        for (int v = 0; v < radiance.rows; ++v) {
            const auto* in = radiance.ptr<float>(v);
            auto* out = image.ptr<uint8_t>(v);
            for (int u = 0; u < radiance.cols; ++u) {
                const double level = g * in[u];
                const double sigma =
                    std::sqrt(read * read + std::max(0.0, level) * g / realism_.electronsPerDn);
                out[u] = cv::saturate_cast<uint8_t>(std::lround(level + sigma * normal(rng)));
            }
        }
        return image;
    }
    for (int v = 0; v < radiance.rows; ++v) {
        const auto* in = radiance.ptr<float>(v);
        auto* out = image.ptr<uint8_t>(v);
        for (int u = 0; u < radiance.cols; ++u) {
            const double level = in[u];
            const double sigma = std::sqrt(realism_.readNoiseDn * realism_.readNoiseDn +
                                           std::max(0.0, level) / realism_.electronsPerDn);
            out[u] = cv::saturate_cast<uint8_t>(std::lround(level + sigma * normal(rng)));
        }
    }
    return image;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
    return {v.x(), v.y(), v.z()};
}

}  // namespace

nlohmann::json toJson(const Realism& r) {
    return {{"led_diameter_mm", r.ledDiameterMm},   {"led_full_radiance_dn", r.ledFullRadianceDn},
            {"psf_sigma_px", r.psfSigmaPx},         {"read_noise_dn", r.readNoiseDn},
            {"electrons_per_dn", r.electronsPerDn}, {"ambient_change", r.ambientChange},
            {"ground_mean_dn", r.groundMeanDn},     {"ground_contrast", r.groundContrast},
            {"background_dn", r.backgroundDn},      {"supersample", r.supersample}};
}

capture::CaptureSet Renderer::renderCaptureSet(const frames::PtuAngles& angles,
                                               const RoverPose& pose, const std::vector<Led>& leds,
                                               double brightness, uint64_t seed,
                                               const CaptureOptions& options) const {
    if (options.exposures < 1 || options.cropMarginPx < 0) {
        throw std::invalid_argument(
            "capture options: exposures must be >= 1 and the crop margin >= 0");
    }
    capture::CaptureSet set;
    set.manifest.imageSize = calibration_.left.imageSize;
    set.manifest.panDeg = angles.panDeg;
    set.manifest.tiltDeg = angles.tiltDeg;
    const cv::Rect whole(cv::Point(0, 0), set.manifest.imageSize);

    // Regions: per camera, each lit LED's square and the all-off box around them.
    std::map<std::pair<Camera, int>, cv::Rect> regions;  // LED index -1: all-off
    for (Camera camera : {Camera::Left, Camera::Right}) {
        cv::Rect offBox;
        for (Led led : leds) {
            cv::Rect r = whole;
            const LedTruth t = truth(camera, angles, pose, led);
            if (options.cropMarginPx > 0 && t.visible) {
                const int reach =
                    static_cast<int>(std::ceil(t.diameterPx / 2 + 3 * realism_.psfSigmaPx)) +
                    options.cropMarginPx;
                const cv::Point centre(static_cast<int>(std::lround(t.pixel.x())),
                                       static_cast<int>(std::lround(t.pixel.y())));
                r = cv::Rect(centre - cv::Point(reach, reach),
                             cv::Size(2 * reach + 1, 2 * reach + 1)) &
                    whole;
            }
            regions[{camera, static_cast<int>(led)}] = r;
            offBox = offBox.empty() ? r : (offBox | r);
        }
        regions[{camera, -1}] = options.cropMarginPx > 0 && !offBox.empty() ? offBox : whole;
    }

    // The ground seen by each camera is the same in every frame of the set.
    const cv::Mat grounds[2] = {renderGround(Camera::Left, angles),
                                renderGround(Camera::Right, angles)};
    uint64_t index = 0;
    auto add = [&](std::vector<Led> lit) {
        LedStates states;
        for (Led led : lit) {
            states[led] = {true, brightness};
        }
        const int key = lit.empty() ? -1 : static_cast<int>(lit.front());
        for (int k = 1; k <= options.exposures; ++k) {
            for (Camera camera : {Camera::Left, Camera::Right}) {
                std::string file = std::string(capture::toString(camera)) + "-";
                file += lit.empty() ? "off" : rosa::ledName(lit.front());
                if (options.exposures > 1) {
                    file += "-" + std::to_string(k);
                }
                const cv::Rect region = regions.at({camera, key});
                capture::Frame frame{camera, lit, file + ".png", std::nullopt};
                if (region != whole) {
                    frame.roi = region;
                }
                set.manifest.frames.push_back(frame);
                const cv::Mat image =
                    renderOver(grounds[camera == Camera::Left ? 0 : 1], camera, angles, pose,
                               states, detail::splitmix(seed, index++));
                set.images.push_back(region == whole ? image : image(region).clone());
            }
        }
    };
    add({});
    for (Led led : leds) {
        add({led});
    }
    nlohmann::json ledTruth = nlohmann::json::object();
    for (Led led : leds) {
        nlohmann::json entry = {{"base_mm", vec(ledBase(pose, led))}};
        for (Camera camera : {Camera::Left, Camera::Right}) {
            const LedTruth t = truth(camera, angles, pose, led);
            entry[capture::toString(camera)] = {{"camera_mm", vec(t.cameraMm)},
                                                {"px", {t.pixel.x(), t.pixel.y()}},
                                                {"diameter_px", t.diameterPx},
                                                {"visible", t.visible}};
        }
        ledTruth[rosa::ledName(led)] = entry;
    }
    set.manifest.truth = nlohmann::json{
        {"source", "rosa render (rosa::scene::Renderer)"},
        {"seed", seed},
        {"rover",
         {{"x_mm", pose.xMm},
          {"y_mm", pose.yMm},
          {"heading_deg", pose.headingDeg},
          {"inclination_deg", pose.inclinationDeg},
          {"led_height_mm", pose.ledHeightMm}}},
        {"brightness", brightness},
        {"realism", toJson(realism_)},
        {"capture", {{"exposures", options.exposures}, {"crop_margin_px", options.cropMarginPx}}},
        {"leds", ledTruth}};
    return set;
}

frames::PtuAngles aimAt(const calib::Calibration& calibration, const Eigen::Vector3d& target,
                        const Eigen::Vector2d& pixel) {
    const frames::LanderFrames chain(calibration.lander);
    auto seen = [&](const frames::PtuAngles& a) {
        const Eigen::Vector3d p = chain.baseToLeftCamera(a) * target;
        return calibration.left.project(p);
    };
    // Start from the direction of the target seen from the rotation centre.
    const Eigen::Vector3d d = target - chain.rotationCentreInBase();
    frames::PtuAngles a{calibration.lander.panSign * frames::radToDeg(std::atan2(-d.y(), -d.x())),
                        frames::radToDeg(std::atan2(d.z(), std::hypot(d.x(), d.y()))) + 14};
    for (int iteration = 0; iteration < 20; ++iteration) {
        const Eigen::Vector2d e = seen(a) - pixel;
        if (e.norm() < 1e-6) {
            break;
        }
        Eigen::Matrix2d j;
        const double h = 1e-4;
        j.col(0) = (seen({a.panDeg + h, a.tiltDeg}) - seen({a.panDeg - h, a.tiltDeg})) / (2 * h);
        j.col(1) = (seen({a.panDeg, a.tiltDeg + h}) - seen({a.panDeg, a.tiltDeg - h})) / (2 * h);
        const Eigen::Vector2d step = j.colPivHouseholderQr().solve(-e);
        a.panDeg += step.x();
        a.tiltDeg += step.y();
    }
    return a;
}

}  // namespace rosa::scene
