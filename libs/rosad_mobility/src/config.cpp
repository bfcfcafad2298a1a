#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "rosa/mobility/can_frames.h"
#include "rosa/mobility_protocol/limits.h"
#include "rosa/rosad_mobility/module_config.h"

namespace rosa::rosad_mobility {
namespace {

using nlohmann::json;

double number(const json& j, const std::string& key, double fallback, const char* where) {
    if (!j.contains(key))
        return fallback;
    if (!j.at(key).is_number() || !std::isfinite(j.at(key).get<double>()))
        throw std::invalid_argument(std::string("mobility config: ") + where + key +
                                    " must be a number");
    return j.at(key).get<double>();
}

void onlyKeys(const json& j, const std::set<std::string>& keys, const char* where) {
    if (!j.is_object())
        throw std::invalid_argument(std::string("mobility config: ") + where +
                                    " must be a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it)
        if (!keys.count(it.key()))
            throw std::invalid_argument(std::string("mobility config: unknown key ") + where +
                                        it.key());
}

// A number in [low, high] (the key is optional: `fallback` when absent).
double bounded(const json& j, const std::string& key, double fallback, double low, double high,
               const char* where, const char* unit) {
    const double v = number(j, key, fallback, where);
    if (!(v >= low && v <= high)) {
        std::ostringstream s;
        s << "mobility config: " << where << key << " is " << v << ": it must be in [" << low
          << ", " << high << "]" << (*unit ? " " : "") << unit;
        throw std::invalid_argument(s.str());
    }
    return v;
}

Duration millis(double ms) {
    return std::chrono::microseconds(std::llround(ms * 1000.0));
}

}  // namespace

MobilityModuleConfig parseMobilityConfig(const json& section) {
    MobilityModuleConfig c;
    if (section.is_null())
        return c;
    if (section.is_object())
        for (const char* gone : {"lander_x_mm", "lander_y_mm", "start"})
            if (section.contains(gone))
                throw std::invalid_argument(
                    std::string("mobility config: ") + gone +
                    " is no longer taken: rosad works in the site frame, whose origin is the "
                    "lander (the geofence's centre); give the rover's start as start_pose "
                    "{\"x_mm\", \"y_mm\", \"heading_deg\"} in that frame");
    onlyKeys(section,
             {"enabled", "parameters", "accelerations", "status_period_ms", "watchdog_timeout_ms",
              "tether_reach_mm", "start_pose", "max_track_speed_mm_s", "arrival_tolerance_mm",
              "localization_max_age_ms", "simulation", "can"},
             "");
    auto& e = c.engine;
    try {
        if (section.contains("parameters"))
            e.parameters = mobility::parametersFromJson(section["parameters"]);
        if (section.contains("accelerations"))
            e.accelerations = mobility::accelerationsFromJson(section["accelerations"]);
    } catch (const std::exception& ex) {
        throw std::invalid_argument(std::string("mobility config: ") + ex.what());
    }
    const double status = number(section, "status_period_ms", 100, "");
    if (status < 10 || status > 5000)
        throw std::invalid_argument("mobility config: status_period_ms must be in [10, 5000]");
    c.status_period = millis(status);
    const double watchdog = number(section, "watchdog_timeout_ms", 1000, "");
    if (watchdog < 0 || watchdog > 60000)
        throw std::invalid_argument(
            "mobility config: watchdog_timeout_ms must be in [0, 60000] (0 turns it off)");
    e.watchdog_timeout = millis(watchdog);
    e.geofence.reach_mm = number(section, "tether_reach_mm", 15000, "");
    if (!(e.geofence.reach_mm > 0 && e.geofence.reach_mm <= mobility::limits::kMaxCoordinate_mm))
        throw std::invalid_argument("mobility config: tether_reach_mm must be in (0, 100000]");
    // The geofence is centred on the lander, the site frame's origin.
    e.geofence.centre_x_mm = 0.0;
    e.geofence.centre_y_mm = 0.0;
    e.limits.max_track_speed_mm_s = number(section, "max_track_speed_mm_s", 300, "");
    if (!(e.limits.max_track_speed_mm_s > 0 &&
          e.limits.max_track_speed_mm_s <= mobility::limits::kMaxTrackSpeedLimit_mm_s))
        throw std::invalid_argument("mobility config: max_track_speed_mm_s must be in (0, 10000]");
    e.limits.arrival_tolerance_mm = bounded(section, "arrival_tolerance_mm", 20, 1, 1000, "", "mm");
    e.fix_max_age = millis(bounded(section, "localization_max_age_ms", 2000, 0, 60000, "", "ms"));
    if (section.contains("start_pose")) {
        // Where the rover starts, in the site frame: odometry starts here, so every pose
        // rosad reports (and every fix it takes) is in the site frame.
        const auto& s = section["start_pose"];
        onlyKeys(s, {"x_mm", "y_mm", "heading_deg"}, "start_pose.");
        for (const char* k : {"x_mm", "y_mm", "heading_deg"})
            if (!s.contains(k))
                throw std::invalid_argument(std::string("mobility config: start_pose needs ") + k);
        e.start = {number(s, "x_mm", 0, "start_pose."), number(s, "y_mm", 0, "start_pose."),
                   mobility::degToRad(number(s, "heading_deg", 90, "start_pose."))};
        if (auto r = mobility::limits::poseProblem(e.start.x_mm, e.start.y_mm, e.start.heading_rad);
            !r.empty())
            throw std::invalid_argument("mobility config: start_pose." + r);
        const double from = std::hypot(e.start.x_mm, e.start.y_mm);
        if (from > e.geofence.reach_mm) {
            std::ostringstream m;
            m << "mobility config: start_pose is " << from
              << " mm from the lander, beyond the tether reach of " << e.geofence.reach_mm << " mm";
            throw std::invalid_argument(m.str());
        }
    }
    c.simulation.start = e.start;
    c.simulation.truth = e.parameters;
    if (section.contains("simulation")) {
        const auto& s = section["simulation"];
        onlyKeys(s, {"left_slip", "right_slip", "speed_noise", "seed", "counts_per_mm"},
                 "simulation.");
        c.simulation.truth.left_slip =
            number(s, "left_slip", c.simulation.truth.left_slip, "simulation.");
        c.simulation.truth.right_slip =
            number(s, "right_slip", c.simulation.truth.right_slip, "simulation.");
        c.simulation.speed_noise = bounded(s, "speed_noise", 0.01, 0, 0.5, "simulation.", "");
        const double seed = bounded(s, "seed", 1, 0, 4294967295.0, "simulation.", "");
        if (seed != std::floor(seed))
            throw std::invalid_argument("mobility config: simulation.seed must be a whole number");
        c.simulation.seed = static_cast<unsigned>(seed);
        c.simulation.counts_per_mm = number(s, "counts_per_mm", 20, "simulation.");
        if (!(c.simulation.counts_per_mm <= 10000))
            throw std::invalid_argument(
                "mobility config: simulation.counts_per_mm must be at most 10000");
        try {
            c.simulation.truth.validate();
        } catch (const std::exception& ex) {
            throw std::invalid_argument(std::string("mobility config: simulation: ") + ex.what());
        }
        if (!(c.simulation.counts_per_mm > 0))
            throw std::invalid_argument(
                "mobility config: simulation.counts_per_mm must be positive");
    }
    if (section.contains("can")) {
        const auto& s = section["can"];
        onlyKeys(s, {"interface", "counts_per_mm", "max_belt_speed_mm_s"}, "can.");
        if (s.contains("interface")) {
            if (!s["interface"].is_string())
                throw std::invalid_argument("mobility config: can.interface must be text");
            c.can.interface = s["interface"].get<std::string>();
        }
        c.can.counts_per_mm = number(s, "counts_per_mm", 20, "can.");
        if (!(c.can.counts_per_mm > 0 && c.can.counts_per_mm <= 10000))
            throw std::invalid_argument("mobility config: can.counts_per_mm must be in (0, 10000]");
        // The speed field of a CAN speed command holds at most 3276.7 mm/s.
        c.can.max_belt_speed_mm_s = number(s, "max_belt_speed_mm_s", 300, "can.");
        if (!(c.can.max_belt_speed_mm_s > 0 &&
              c.can.max_belt_speed_mm_s <= mobility::can::kMaxSpeed_mm_s))
            throw std::invalid_argument(
                "mobility config: can.max_belt_speed_mm_s must be in (0, 3276.7]");
    }
    try {
        mobility::validate(c.engine);
    } catch (const std::exception& ex) {
        throw std::invalid_argument(std::string("mobility config: ") + ex.what());
    }
    return c;
}

}  // namespace rosa::rosad_mobility
