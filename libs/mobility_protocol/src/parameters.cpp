#include "rosa/mobility_protocol/parameters.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rosa::mobility {
namespace {

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

void requireFinite(const char* name, double v) {
    if (!std::isfinite(v))
        throw InvalidParameter(std::string(name) + " must be a finite number");
}

}  // namespace

void MobilityParameters::validate() const {
    requireFinite("track_baseline_mm", track_baseline_mm);
    requireFinite("cm_to_left_track_mm", cm_to_left_track_mm);
    requireFinite("cm_to_right_track_mm", cm_to_right_track_mm);
    requireFinite("left_slip", left_slip);
    requireFinite("right_slip", right_slip);
    requireFinite("zero_angle_tolerance_deg", zero_angle_tolerance_deg);
    requireFinite("infinite_radius_tolerance", infinite_radius_tolerance);
    requireFinite("minimum_turn_radius_mm", minimum_turn_radius_mm);
    if (track_baseline_mm <= 0.0)
        throw InvalidParameter("track_baseline_mm is " + num(track_baseline_mm) +
                               ": the track baseline must be positive");
    if (track_baseline_mm > kMaxBaseline_mm)
        throw InvalidParameter("track_baseline_mm is " + num(track_baseline_mm) +
                               ": the track baseline must be at most " + num(kMaxBaseline_mm) +
                               " mm");
    if (cm_to_left_track_mm < 0.0 || cm_to_right_track_mm < 0.0)
        throw InvalidParameter("CM to track distances must not be negative (left " +
                               num(cm_to_left_track_mm) + " mm, right " +
                               num(cm_to_right_track_mm) + " mm)");
    const double sum = cm_to_left_track_mm + cm_to_right_track_mm;
    if (std::abs(sum - track_baseline_mm) > 0.05)
        throw InvalidParameter("CM to left track (" + num(cm_to_left_track_mm) +
                               " mm) + CM to right track (" + num(cm_to_right_track_mm) +
                               " mm) = " + num(sum) + " mm must equal the track baseline (" +
                               num(track_baseline_mm) + " mm) within 0.05 mm");
    if (left_slip < 0.0 || left_slip >= 1.0)
        throw InvalidParameter("left_slip is " + num(left_slip) +
                               ": a slip must be in [0, 1) (1 would mean no grip at all)");
    if (right_slip < 0.0 || right_slip >= 1.0)
        throw InvalidParameter("right_slip is " + num(right_slip) +
                               ": a slip must be in [0, 1) (1 would mean no grip at all)");
    if (zero_angle_tolerance_deg < 0.0 || zero_angle_tolerance_deg > 10.0)
        throw InvalidParameter("zero_angle_tolerance_deg is " + num(zero_angle_tolerance_deg) +
                               ": it must be in [0, 10] degrees");
    if (infinite_radius_tolerance < 0.0 || infinite_radius_tolerance > 1e-2)
        throw InvalidParameter("infinite_radius_tolerance is " + num(infinite_radius_tolerance) +
                               ": it must be in [0, 0.01] (a curvature in 1/mm)");
    if (minimum_turn_radius_mm < 0.0)
        throw InvalidParameter("minimum_turn_radius_mm is " + num(minimum_turn_radius_mm) +
                               ": it must not be negative");
    if (minimum_turn_radius_mm > 100000.0)
        throw InvalidParameter("minimum_turn_radius_mm is " + num(minimum_turn_radius_mm) +
                               ": more than 100 m leaves no turn possible");
    if (speed_samples < 1 || speed_samples > 1000)
        throw InvalidParameter("speed_samples is " + std::to_string(speed_samples) +
                               ": it must be in [1, 1000]");
}

void AccelerationSettings::validate() const {
    const std::pair<const char*, double> fields[] = {
        {"left_acceleration_mm_s2", left_acceleration_mm_s2},
        {"left_deceleration_mm_s2", left_deceleration_mm_s2},
        {"right_acceleration_mm_s2", right_acceleration_mm_s2},
        {"right_deceleration_mm_s2", right_deceleration_mm_s2},
    };
    for (const auto& [name, value] : fields) {
        requireFinite(name, value);
        if (value < kMinimum_mm_s2 || value > kMaximum_mm_s2)
            throw InvalidParameter(std::string(name) + " is " + num(value) + ": it must be in [" +
                                   num(kMinimum_mm_s2) + ", " + num(kMaximum_mm_s2) +
                                   "] mm/s^2 (below it a stop would take too long)");
    }
}

nlohmann::json toJson(const MobilityParameters& p) {
    return {{"track_baseline_mm", p.track_baseline_mm},
            {"cm_to_left_track_mm", p.cm_to_left_track_mm},
            {"cm_to_right_track_mm", p.cm_to_right_track_mm},
            {"left_slip", p.left_slip},
            {"right_slip", p.right_slip},
            {"zero_angle_tolerance_deg", p.zero_angle_tolerance_deg},
            {"infinite_radius_tolerance", p.infinite_radius_tolerance},
            {"minimum_turn_radius_mm", p.minimum_turn_radius_mm},
            {"speed_samples", p.speed_samples}};
}

nlohmann::json toJson(const AccelerationSettings& a) {
    return {{"left_acceleration_mm_s2", a.left_acceleration_mm_s2},
            {"left_deceleration_mm_s2", a.left_deceleration_mm_s2},
            {"right_acceleration_mm_s2", a.right_acceleration_mm_s2},
            {"right_deceleration_mm_s2", a.right_deceleration_mm_s2}};
}

namespace {

template <typename Fields>
void assign(const nlohmann::json& j, const char* what, Fields& fields) {
    if (!j.is_object())
        throw InvalidParameter(std::string(what) + " must be a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it) {
        bool known = false;
        for (auto& [name, target] : fields) {
            if (it.key() != name)
                continue;
            known = true;
            if (!it.value().is_number())
                throw InvalidParameter(std::string(what) + " field " + it.key() +
                                       " must be a number");
            *target = it.value().template get<double>();
        }
        if (!known)
            throw InvalidParameter(std::string(what) + " has an unknown field " + it.key());
    }
}

}  // namespace

MobilityParameters parametersFromJson(const nlohmann::json& j, MobilityParameters base) {
    double samples = base.speed_samples;
    std::pair<std::string, double*> fields[] = {
        {"track_baseline_mm", &base.track_baseline_mm},
        {"cm_to_left_track_mm", &base.cm_to_left_track_mm},
        {"cm_to_right_track_mm", &base.cm_to_right_track_mm},
        {"left_slip", &base.left_slip},
        {"right_slip", &base.right_slip},
        {"zero_angle_tolerance_deg", &base.zero_angle_tolerance_deg},
        {"infinite_radius_tolerance", &base.infinite_radius_tolerance},
        {"minimum_turn_radius_mm", &base.minimum_turn_radius_mm},
        {"speed_samples", &samples},
    };
    assign(j, "parameters", fields);
    if (samples != std::floor(samples))
        throw InvalidParameter("speed_samples is " + num(samples) + ": it must be a whole number");
    base.speed_samples = static_cast<int>(std::clamp(samples, -1.0, 1000001.0));
    base.validate();
    return base;
}

AccelerationSettings accelerationsFromJson(const nlohmann::json& j, AccelerationSettings base) {
    std::pair<std::string, double*> fields[] = {
        {"left_acceleration_mm_s2", &base.left_acceleration_mm_s2},
        {"left_deceleration_mm_s2", &base.left_deceleration_mm_s2},
        {"right_acceleration_mm_s2", &base.right_acceleration_mm_s2},
        {"right_deceleration_mm_s2", &base.right_deceleration_mm_s2},
    };
    assign(j, "accelerations", fields);
    base.validate();
    return base;
}

}  // namespace rosa::mobility
