#include "rosa/scene/field.h"

#include "splitmix.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>

#include "rosa/core/led.h"

namespace rosa::scene {

namespace {

using detail::splitmix;

// Uniform in [0, 1) from a 64-bit hash.
double unit(uint64_t h) {
    return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// One stream per effect: switching one effect off leaves the others' draws as they were.
enum Stream : uint64_t {
    kIntrinsics = 1,
    kPose,
    kAxisOffset,
    kEncoderZero,
    kSensor,
    kLedPlacement,
    kWebcamLeft,
    kWebcamRight
};

struct Draw {
    std::mt19937_64 rng;
    std::normal_distribution<double> normal{0.0, 1.0};
    Draw(uint64_t seed, Stream s) : rng(splitmix(seed, s)) {}
    double gauss(double sigma) { return sigma * normal(rng); }
    double uniform(double half) { return half * (2 * unit(rng()) - 1); }
};

Eigen::Matrix3d smallRotation(Draw& d, const double sigmaDeg[3]) {
    const double k = M_PI / 180;
    return (Eigen::AngleAxisd(d.gauss(sigmaDeg[0] * k), Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(d.gauss(sigmaDeg[1] * k), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(d.gauss(sigmaDeg[2] * k), Eigen::Vector3d::UnitZ()))
        .toRotationMatrix();
}

void check(bool ok, const char* what) {
    if (!ok)
        throw std::invalid_argument(std::string("field effects: ") + what);
}

}  // namespace

FieldEffects FieldEffects::none(std::uint64_t seed) {
    FieldEffects e;
    e.seed = seed;
    e.cameraIntrinsics = e.cameraPose = e.ptuAxisOffset = e.encoderZero = false;
    e.sensor = e.compression = e.motionBlur = e.lateFrames = e.droppedFrames = false;
    e.timestampJitter = e.ledPlacement = false;
    return e;
}

namespace {

// The switches by name, in the report's order.
template <typename Effects>
auto switches(Effects& e) {
    return std::array<std::pair<decltype(&e.sensor), const char*>, 11>{{
        {&e.cameraIntrinsics, "camera_intrinsics"},
        {&e.cameraPose, "camera_pose"},
        {&e.ptuAxisOffset, "ptu_axis_offset"},
        {&e.encoderZero, "ptu_encoder_zero"},
        {&e.sensor, "sensor_gain_noise"},
        {&e.compression, "jpeg_compression"},
        {&e.motionBlur, "motion_blur"},
        {&e.lateFrames, "late_frames"},
        {&e.droppedFrames, "dropped_frames"},
        {&e.timestampJitter, "timestamp_jitter"},
        {&e.ledPlacement, "led_placement"},
    }};
}

}  // namespace

std::vector<std::string> FieldEffects::enabled() const {
    std::vector<std::string> out;
    for (const auto& [on, name] : switches(*this))
        if (*on)
            out.emplace_back(name);
    return out;
}

std::vector<std::string> FieldEffects::names() {
    FieldEffects e;
    std::vector<std::string> out;
    for (const auto& [on, name] : switches(e))
        out.emplace_back(name);
    return out;
}

void FieldEffects::set(const std::string& name, bool on) {
    for (const auto& [flag, known] : switches(*this)) {
        if (name == known) {
            *flag = on;
            return;
        }
    }
    std::string list;
    for (const std::string& n : names())
        list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown field effect '" + name + "' (known: " + list + ")");
}

void FieldEffects::validate() const {
    auto sigma = [](double s, double max) { return std::isfinite(s) && s >= 0 && s <= max; };
    check(sigma(fxSigmaPx, 100) && sigma(fySigmaPx, 100) && sigma(oxSigmaPx, 100) &&
              sigma(oySigmaPx, 100),
          "intrinsic sigmas must be 0..100 px");
    check(sigma(poseRotationSigmaDeg[0], 5) && sigma(poseRotationSigmaDeg[1], 5) &&
              sigma(poseRotationSigmaDeg[2], 5),
          "pose rotation sigmas must be 0..5 deg");
    check(sigma(mountTranslationSigmaMm, 100) && sigma(stereoTranslationSigmaMm, 100),
          "pose translation sigmas must be 0..100 mm");
    check(sigma(axisOffsetSigmaMm, 50), "the PTU axis offset sigma must be 0..50 mm");
    check(sigma(encoderZeroSigmaDeg, 5), "the encoder zero sigma must be 0..5 deg");
    check(sigma(gainSigma, 0.5), "the gain sigma must be 0..0.5");
    check(sigma(readNoiseDn, 50), "the read noise must be 0..50 grey levels");
    check(jpegQuality >= 1 && jpegQuality <= 100, "the JPEG quality must be 1..100");
    check(std::isfinite(lateProbability) && lateProbability >= 0 && lateProbability <= 0.5,
          "the late-frame probability must be 0..0.5");
    check(std::isfinite(lateMaxFrames) && lateMaxFrames > 0 && lateMaxFrames <= 3,
          "a late frame is late by at most 0 < n <= 3 periods");
    check(std::isfinite(dropProbability) && dropProbability >= 0 && dropProbability <= 0.5,
          "the drop probability must be 0..0.5");
    check(sigma(timestampJitterMs, 10), "the timestamp jitter must be 0..10 ms");
    check(sigma(ledPlacementMm, 20), "the LED placement must be 0..20 mm");
}

bool WebcamEffects::dropped(std::uint64_t frame) const {
    return dropProbability > 0 && unit(splitmix(seed, 3 * frame)) < dropProbability;
}

double WebcamEffects::latenessFrames(std::uint64_t frame) const {
    if (!(lateProbability > 0))
        return 0;
    const uint64_t h = splitmix(seed, 3 * frame + 1);
    if (unit(h) >= lateProbability)
        return 0;
    // Uniform in (0, lateMaxFrames]: from the same hash's other bits.
    return lateMaxFrames * (1 - unit(splitmix(h, 7)));
}

double WebcamEffects::jitterMs(std::uint64_t frame) const {
    if (!(timestampJitterMs > 0))
        return 0;
    std::mt19937_64 rng(splitmix(seed, 3 * frame + 2));
    std::normal_distribution<double> normal(0.0, 1.0);
    return timestampJitterMs * std::clamp(normal(rng), -3.0, 3.0);
}

FieldWorld drawFieldWorld(const calib::Calibration& nominal, const FieldEffects& e) {
    e.validate();
    FieldWorld w;
    w.effects = e;
    w.nominal = nominal;
    w.cameras = nominal;
    w.cameras.name = nominal.name + " (field: as built)";
    if (e.cameraIntrinsics) {
        Draw d(e.seed, kIntrinsics);
        for (calib::CameraModel* m : {&w.cameras.left, &w.cameras.right}) {
            m->fx += d.gauss(e.fxSigmaPx);
            m->fy += d.gauss(e.fySigmaPx);
            m->ox += d.gauss(e.oxSigmaPx);
            m->oy += d.gauss(e.oySigmaPx);
        }
    }
    if (e.cameraPose) {
        Draw d(e.seed, kPose);
        // The left camera turned about its own centre and shifted, in its own frame:
        // P_c' = dR P_c + dt, with P_c = R1 (P_p + T2) + T1.
        const Eigen::Matrix3d dR1 = smallRotation(d, e.poseRotationSigmaDeg);
        const Eigen::Vector3d dt1(d.gauss(e.mountTranslationSigmaMm),
                                  d.gauss(e.mountTranslationSigmaMm),
                                  d.gauss(e.mountTranslationSigmaMm));
        w.cameras.lander.R1 = dR1 * nominal.lander.R1;
        w.cameras.lander.T1 = dR1 * nominal.lander.T1 + dt1;
        // The right camera likewise against the left: X_right' = dR X_right + dt.
        const Eigen::Matrix3d dR2 = smallRotation(d, e.poseRotationSigmaDeg);
        const Eigen::Vector3d dt2(d.gauss(e.stereoTranslationSigmaMm),
                                  d.gauss(e.stereoTranslationSigmaMm),
                                  d.gauss(e.stereoTranslationSigmaMm));
        w.cameras.stereo.R = dR2 * nominal.stereo.R;
        w.cameras.stereo.T = dR2 * nominal.stereo.T + dt2;
    }
    if (e.ptuAxisOffset) {
        Draw d(e.seed, kAxisOffset);
        w.asBuilt.tiltAxisOffsetMm =
            Eigen::Vector3d(d.gauss(e.axisOffsetSigmaMm), 0, d.gauss(e.axisOffsetSigmaMm));
    }
    if (e.encoderZero) {
        Draw d(e.seed, kEncoderZero);
        w.panZeroDeg = d.gauss(e.encoderZeroSigmaDeg);
        w.tiltZeroDeg = d.gauss(e.encoderZeroSigmaDeg);
    }
    if (e.sensor) {
        Draw d(e.seed, kSensor);
        for (double& g : w.asBuilt.gain)
            g = std::clamp(1 + d.gauss(e.gainSigma), 0.5, 1.5);
        w.asBuilt.readNoiseDn = e.readNoiseDn;
    }
    if (e.ledPlacement) {
        Draw d(e.seed, kLedPlacement);
        for (Eigen::Vector3d& o : w.asBuilt.ledOffsetMm)
            o = Eigen::Vector3d(d.uniform(e.ledPlacementMm), d.uniform(e.ledPlacementMm),
                                d.uniform(e.ledPlacementMm));
    }
    int k = 0;
    for (WebcamEffects* c : {&w.left, &w.right}) {
        c->seed = splitmix(e.seed, k++ == 0 ? kWebcamLeft : kWebcamRight);
        c->jpegQuality = e.compression ? e.jpegQuality : 0;
        c->motionBlur = e.motionBlur;
        c->lateProbability = e.lateFrames ? e.lateProbability : 0;
        c->lateMaxFrames = e.lateFrames ? e.lateMaxFrames : 0;
        c->dropProbability = e.droppedFrames ? e.dropProbability : 0;
        c->timestampJitterMs = e.timestampJitter ? e.timestampJitterMs : 0;
    }
    return w;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
    auto r = [](double x) { return std::round(x * 1000) / 1000; };
    return {r(v.x()), r(v.y()), r(v.z())};
}

nlohmann::json camera(const calib::CameraModel& as, const calib::CameraModel& nominal) {
    auto r = [](double x) { return std::round(x * 1000) / 1000; };
    return {{"fx_px", r(as.fx - nominal.fx)},
            {"fy_px", r(as.fy - nominal.fy)},
            {"ox_px", r(as.ox - nominal.ox)},
            {"oy_px", r(as.oy - nominal.oy)}};
}

double angleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a * b.transpose()).angle() * 180 / M_PI;
}

}  // namespace

nlohmann::json toJson(const FieldEffects& e) {
    nlohmann::json sizes = nlohmann::json::object();
    if (e.cameraIntrinsics)
        sizes["camera_intrinsics"] = {{"fx_sigma_px", e.fxSigmaPx},
                                      {"fy_sigma_px", e.fySigmaPx},
                                      {"ox_sigma_px", e.oxSigmaPx},
                                      {"oy_sigma_px", e.oySigmaPx}};
    if (e.cameraPose)
        sizes["camera_pose"] = {
            {"rotation_sigma_deg",
             {e.poseRotationSigmaDeg[0], e.poseRotationSigmaDeg[1], e.poseRotationSigmaDeg[2]}},
            {"mount_translation_sigma_mm", e.mountTranslationSigmaMm},
            {"stereo_translation_sigma_mm", e.stereoTranslationSigmaMm}};
    if (e.ptuAxisOffset)
        sizes["ptu_axis_offset"] = {{"sigma_mm", e.axisOffsetSigmaMm}};
    if (e.encoderZero)
        sizes["ptu_encoder_zero"] = {{"sigma_deg", e.encoderZeroSigmaDeg}};
    if (e.sensor)
        sizes["sensor_gain_noise"] = {{"gain_sigma", e.gainSigma},
                                      {"read_noise_dn", e.readNoiseDn}};
    if (e.compression)
        sizes["jpeg_compression"] = {{"quality", e.jpegQuality}};
    if (e.motionBlur)
        sizes["motion_blur"] = {
            {"over", "the exposure, from the PTU's angles at its start and end"}};
    if (e.lateFrames)
        sizes["late_frames"] = {{"probability", e.lateProbability},
                                {"max_frames", e.lateMaxFrames}};
    if (e.droppedFrames)
        sizes["dropped_frames"] = {{"probability", e.dropProbability}};
    if (e.timestampJitter)
        sizes["timestamp_jitter"] = {{"sigma_ms", e.timestampJitterMs}};
    if (e.ledPlacement)
        sizes["led_placement"] = {{"uniform_half_width_mm", e.ledPlacementMm}};
    return {{"seed", e.seed}, {"effects", e.enabled()}, {"sizes", sizes}};
}

nlohmann::json toJson(const FieldWorld& w) {
    nlohmann::json j = toJson(w.effects);
    // What was drawn, against the nominal model.
    nlohmann::json drawn = nlohmann::json::object();
    drawn["left_intrinsics_delta"] = camera(w.cameras.left, w.nominal.left);
    drawn["right_intrinsics_delta"] = camera(w.cameras.right, w.nominal.right);
    drawn["left_mount_rotation_deg"] = angleDeg(w.cameras.lander.R1, w.nominal.lander.R1);
    drawn["left_mount_t1_delta_mm"] = vec(w.cameras.lander.T1 - w.nominal.lander.T1);
    drawn["stereo_rotation_deg"] = angleDeg(w.cameras.stereo.R, w.nominal.stereo.R);
    drawn["stereo_t_delta_mm"] = vec(w.cameras.stereo.T - w.nominal.stereo.T);
    drawn["ptu_tilt_axis_offset_mm"] = vec(w.asBuilt.tiltAxisOffsetMm);
    drawn["ptu_encoder_zero_deg"] = {w.panZeroDeg, w.tiltZeroDeg};
    drawn["camera_gain"] = {w.asBuilt.gain[0], w.asBuilt.gain[1]};
    nlohmann::json leds = nlohmann::json::object();
    for (rosa::Led led : rosa::kAllLeds)
        leds[rosa::ledName(led)] = vec(w.asBuilt.ledOffsetMm[static_cast<std::size_t>(led)]);
    drawn["led_offset_mm"] = leds;
    j["drawn"] = drawn;
    return j;
}

}  // namespace rosa::scene
