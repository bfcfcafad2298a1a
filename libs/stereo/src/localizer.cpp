#include "rosa/stereo/localizer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rosa::stereo {

using capture::Camera;
using rosa::Led;

LocalizerSettings LocalizerSettings::thesis() {
    LocalizerSettings s;
    s.detector.method = leds::CentroidMethod::PlainMean;
    s.method = Method::Thesis;
    return s;
}

Localizer::Localizer(const calib::Calibration& calibration, LocalizerSettings settings)
    : triangulator_(calibration), frames_(calibration.lander), settings_(settings) {}

namespace {

std::string describe(const char* camera, const leds::Detection& d) {
    std::ostringstream out;
    out << camera << " camera: " << leds::toString(d.status);
    if (!d.message.empty()) {
        out << " (" << d.message << ")";
    }
    return out.str();
}

}  // namespace

leds::Detection Localizer::detect(const capture::Exposures& off, const capture::Exposures& on,
                                  cv::Size imageSize) const {
    if (off.empty() || on.empty() || (on.region & off.region) != on.region) {
        leds::Detection d;
        d.status = leds::DetectionStatus::BadInput;
        d.message = "the lit frames' region is not inside the all-off frames' region";
        return d;
    }
    const auto count = [this](size_t available) {
        return settings_.maxExposures > 0
                   ? std::min(available, static_cast<size_t>(settings_.maxExposures))
                   : available;
    };
    const cv::Rect inOff(on.region.tl() - off.region.tl(), on.region.size());
    std::vector<cv::Mat> offImages, onImages;
    for (size_t i = 0; i < count(off.images.size()); ++i) {
        offImages.push_back(off.images[i](inOff));
    }
    for (size_t i = 0; i < count(on.images.size()); ++i) {
        onImages.push_back(on.images[i]);
    }
    leds::DetectorSettings s = settings_.detector;
    // A crop holds part of the image: the blob-size limit stays a fraction of the whole,
    // and the noise estimate samples more densely (down to every pixel) so that it still
    // rests on about a thousand pixels.
    s.maxAreaFraction *= static_cast<double>(imageSize.area()) / on.region.area();
    const int denseStep = std::max(1, static_cast<int>(std::sqrt(on.region.area() / 1000.0)));
    s.statisticsStep = std::min(s.statisticsStep, denseStep);
    leds::Detection d = leds::detectLed(offImages, onImages, s);
    if (d.ok()) {
        d.centroid += cv::Point2d(on.region.tl());
    }
    for (leds::Candidate& c : d.candidates) {
        c.centroid += cv::Point2d(on.region.tl());
    }
    return d;
}

LedResult Localizer::localizeLed(const capture::Exposures& leftOff,
                                 const capture::Exposures& leftOn,
                                 const capture::Exposures& rightOff,
                                 const capture::Exposures& rightOn, const frames::PtuAngles& angles,
                                 cv::Size imageSize, const Eigen::Vector3d* predictedBaseMm) const {
    LedResult r;
    r.left = detect(leftOff, leftOn, imageSize);
    r.right = detect(rightOff, rightOn, imageSize);
    r.exposures = static_cast<int>(std::min(leftOn.images.size(), rightOn.images.size()));
    if (settings_.maxExposures > 0) {
        r.exposures = std::min(r.exposures, settings_.maxExposures);
    }
    const auto usable = [](const leds::Detection& d) {
        return d.ok() || d.status == leds::DetectionStatus::Ambiguous;
    };
    if (!usable(r.left) || !usable(r.right)) {
        r.error = !usable(r.left) ? describe("left", r.left) : describe("right", r.right);
        return r;
    }
    if (!r.left.ok() || !r.right.ok()) {
        return choosePair(r, angles, predictedBaseMm);
    }
    const StereoPoint p =
        triangulator_.triangulate({r.left.centroid.x, r.left.centroid.y},
                                  {r.right.centroid.x, r.right.centroid.y}, settings_.method);
    r.chosenBy = "single blob";
    r.saturated = r.left.saturated || r.right.saturated;
    r.cameraMm = p.leftCamera;
    r.residualPx = p.residualPx;
    r.baseMm = frames_.leftCameraToBase(angles) * p.leftCamera;
    if (!(p.leftCamera.z() > 0)) {
        r.error = "triangulated behind the cameras (mismatched blobs?)";
        return r;
    }
    if (!(p.residualPx <= settings_.maxResidualPx)) {
        std::ostringstream why;
        why << "reprojection residual " << p.residualPx << " px above " << settings_.maxResidualPx
            << " px: the blobs are not the same LED";
        r.error = why.str();
        return r;
    }
    r.ok = true;
    return r;
}

namespace {

// A clear detection as the single candidate of its camera.
std::vector<leds::Candidate> candidatesOf(const leds::Detection& d) {
    if (!d.ok()) {
        return d.candidates;
    }
    leds::Candidate c;
    c.centroid = d.centroid;
    c.area = d.area;
    c.signal = d.signal;
    c.peak = d.peak;
    c.saturated = d.saturated;
    return {c};
}

// The detection a chosen candidate stands for.
void adopt(leds::Detection& d, const leds::Candidate& c) {
    d.status = leds::DetectionStatus::Ok;
    d.centroid = c.centroid;
    d.area = c.area;
    d.signal = c.signal;
    d.peak = c.peak;
    d.saturated = c.saturated;
    d.contrast = d.noise > 0 ? c.peak / d.noise : INFINITY;
}

}  // namespace

LedResult Localizer::choosePair(LedResult r, const frames::PtuAngles& angles,
                                const Eigen::Vector3d* predictedBaseMm) const {
    struct Pair {
        leds::Candidate left, right;
        StereoPoint point;
        Eigen::Vector3d baseMm;
        double predictionMm = 0;
    };
    const Eigen::Isometry3d toBase = frames_.leftCameraToBase(angles);
    std::vector<Pair> consistent;
    for (const leds::Candidate& l : candidatesOf(r.left)) {
        for (const leds::Candidate& rc : candidatesOf(r.right)) {
            const StereoPoint p = triangulator_.triangulate(
                {l.centroid.x, l.centroid.y}, {rc.centroid.x, rc.centroid.y}, settings_.method);
            if (p.leftCamera.z() > 0 && p.residualPx <= settings_.maxResidualPx) {
                Pair pair{l, rc, p, toBase * p.leftCamera, 0};
                if (predictedBaseMm) {
                    pair.predictionMm = (pair.baseMm - *predictedBaseMm).norm();
                }
                consistent.push_back(pair);
            }
        }
    }
    std::ostringstream why;
    if (consistent.empty()) {
        why << "ambiguous, and no pair of the candidates (" << candidatesOf(r.left).size()
            << " left, " << candidatesOf(r.right).size()
            << " right) satisfies the epipolar constraint within " << settings_.maxResidualPx
            << " px";
        r.error = why.str();
        return r;
    }
    const Pair* chosen = nullptr;
    if (consistent.size() == 1) {
        chosen = &consistent.front();
        r.chosenBy = "epipolar";
    } else if (predictedBaseMm) {
        std::sort(consistent.begin(), consistent.end(),
                  [](const Pair& a, const Pair& b) { return a.predictionMm < b.predictionMm; });
        const Pair& best = consistent[0];
        const Pair& next = consistent[1];
        if (best.predictionMm <= settings_.predictionGateMm &&
            next.predictionMm >= settings_.predictionMargin * best.predictionMm) {
            chosen = &best;
            r.chosenBy = "prediction";
        } else {
            why << consistent.size()
                << " candidate pairs satisfy the epipolar constraint and the prediction does "
                   "not single one out (nearest "
                << best.predictionMm << " mm, next " << next.predictionMm << " mm)";
        }
    } else {
        why << consistent.size()
            << " candidate pairs satisfy the epipolar constraint and there is no predicted "
               "position to choose by";
    }
    if (!chosen) {
        r.error = why.str();
        return r;
    }
    adopt(r.left, chosen->left);
    adopt(r.right, chosen->right);
    r.saturated = r.left.saturated || r.right.saturated;
    r.cameraMm = chosen->point.leftCamera;
    r.residualPx = chosen->point.residualPx;
    r.baseMm = chosen->baseMm;
    r.ok = true;
    return r;
}

Localization Localizer::localize(const capture::CaptureSet& set,
                                 const Predictions* predicted) const {
    Localization out;
    const frames::PtuAngles angles{set.manifest.panDeg, set.manifest.tiltDeg};
    const capture::Exposures leftOff = set.exposures(Camera::Left, {});
    const capture::Exposures rightOff = set.exposures(Camera::Right, {});
    for (Led led : rosa::kAllLeds) {
        const capture::Exposures leftOn = set.exposures(Camera::Left, {led});
        const capture::Exposures rightOn = set.exposures(Camera::Right, {led});
        if (leftOn.empty() && rightOn.empty()) {
            if (led == Led::Middle) {
                out.leds[led].error = "the set has no frames with the middle LED lit";
            }
            continue;
        }
        LedResult& r = out.leds[led];
        if (leftOff.empty() || rightOff.empty()) {
            r.error = "the set lacks the all-off frame of the left or right camera";
        } else if (leftOn.empty() || rightOn.empty()) {
            r.error = std::string("the set has the ") + rosa::ledName(led) +
                      " LED lit in one camera only";
        } else {
            const Eigen::Vector3d* prediction = nullptr;
            if (predicted) {
                auto it = predicted->find(led);
                prediction = it == predicted->end() ? nullptr : &it->second;
            }
            r = localizeLed(leftOff, leftOn, rightOff, rightOn, angles, set.manifest.imageSize,
                            prediction);
        }
    }
    const auto found = [&](Led led) {
        auto it = out.leds.find(led);
        return it != out.leds.end() && it->second.ok;
    };
    if (found(Led::Middle)) {
        out.positionOk = true;
        out.roverBaseMm = out.leds[Led::Middle].baseMm;
    }
    // The widest pair of the line gives the best angle.
    const std::pair<Led, Led> pairs[] = {
        {Led::Rear, Led::Front}, {Led::Middle, Led::Front}, {Led::Rear, Led::Middle}};
    for (const auto& [back, ahead] : pairs) {
        if (found(back) && found(ahead)) {
            out.attitude = frames::attitudeFromLeds(out.leds[back].baseMm, out.leds[ahead].baseMm);
            out.attitudeFrom = std::string(rosa::ledName(back)) + "-" + rosa::ledName(ahead);
            break;
        }
    }
    if (!out.attitude) {
        out.attitudeError = "heading and inclination need two of the three LEDs";
    }
    return out;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
    auto round = [](double x) { return std::round(x * 100.0) / 100.0; };
    return {round(v.x()), round(v.y()), round(v.z())};
}

nlohmann::json px(const cv::Point2d& p) {
    auto round = [](double x) { return std::round(x * 1000.0) / 1000.0; };
    return {round(p.x), round(p.y)};
}

}  // namespace

nlohmann::json toJson(const Localization& result) {
    nlohmann::json leds = nlohmann::json::object();
    for (const auto& [led, r] : result.leds) {
        if (r.ok) {
            leds[rosa::ledName(led)] = {{"left_px", px(r.left.centroid)},
                                        {"right_px", px(r.right.centroid)},
                                        {"camera_mm", vec(r.cameraMm)},
                                        {"base_mm", vec(r.baseMm)},
                                        {"residual_px", std::round(r.residualPx * 1e4) / 1e4},
                                        {"exposures", r.exposures},
                                        {"chosen_by", r.chosenBy},
                                        {"saturated", r.saturated}};
        } else {
            leds[rosa::ledName(led)] = {{"error", r.error}};
        }
    }
    nlohmann::json rover = nlohmann::json::object();
    if (result.positionOk) {
        rover["base_mm"] = vec(result.roverBaseMm);
    } else {
        rover["error"] = "the middle LED was not localized";
    }
    if (result.attitude) {
        rover["heading_deg"] = std::round(result.attitude->headingDeg * 100.0) / 100.0;
        rover["inclination_deg"] = std::round(result.attitude->inclinationDeg * 100.0) / 100.0;
        rover["attitude_from"] = result.attitudeFrom;
    } else {
        rover["attitude_error"] = result.attitudeError;
    }
    return {{"leds", leds}, {"rover", rover}};
}

}  // namespace rosa::stereo
