#include <algorithm>
#include <cmath>
#include <optional>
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

// A duration in milliseconds, range-checked as it will be used: converted (to whole
// microseconds) first, so 1e-300 ms is 0 ms, and 0 ms is out of any range that starts above.
Duration millis(const json& j, const std::string& key, double fallback, double low_ms,
                double high_ms, const char* where) {
    const double ms = number(j, key, fallback, where);
    std::optional<std::chrono::microseconds> used;
    if (std::abs(ms) <= 1e12)
        used = std::chrono::microseconds(std::llround(ms * 1000.0));
    const auto low = std::chrono::microseconds(std::llround(low_ms * 1000.0));
    const auto high = std::chrono::microseconds(std::llround(high_ms * 1000.0));
    if (!used || *used < low || *used > high) {
        std::ostringstream s;
        s << "mobility config: " << where << key << " is " << ms << " ms";
        if (used)
            s << " (used as " << std::chrono::duration<double, std::milli>(*used).count() << " ms)";
        s << ": it must be in [" << low_ms << ", " << high_ms << "] ms";
        throw std::invalid_argument(s.str());
    }
    return *used;
}

// A set of hub module names: a non-empty array of distinct non-empty strings.
std::vector<std::string> names(const json& j, const char* key) {
    if (!j.is_array() || j.empty() || j.size() > 64)
        throw std::invalid_argument(std::string("mobility config: ") + key +
                                    " must be a list of 1 to 64 hub module names");
    std::vector<std::string> out;
    for (const auto& v : j) {
        if (!v.is_string() || v.get<std::string>().empty() || v.get<std::string>().size() > 255)
            throw std::invalid_argument(std::string("mobility config: ") + key +
                                        " must hold hub module names (text, 1..255 bytes)");
        if (std::find(out.begin(), out.end(), v.get<std::string>()) != out.end())
            throw std::invalid_argument(std::string("mobility config: ") + key + " names " +
                                        v.dump(-1, ' ', false, json::error_handler_t::replace) +
                                        " twice");
        out.push_back(v.get<std::string>());
    }
    return out;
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
              "localization_max_age_ms", "fix_sources", "fix_gate", "simulation", "can"},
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
    c.status_period = millis(section, "status_period_ms", 100, 10, 5000, "");
    // The watchdog is off only by the word "off": no number (0, 1e-300) turns it off.
    if (section.contains("watchdog_timeout_ms") && section["watchdog_timeout_ms"].is_string()) {
        if (section["watchdog_timeout_ms"] != "off")
            throw std::invalid_argument(
                "mobility config: watchdog_timeout_ms must be a number of ms in [100, 60000] or "
                "\"off\"");
        e.watchdog_timeout.reset();
    } else {
        try {
            e.watchdog_timeout = millis(section, "watchdog_timeout_ms", 1000, 100, 60000, "");
        } catch (const std::invalid_argument& ex) {
            throw std::invalid_argument(std::string(ex.what()) +
                                        " (\"off\" turns the watchdog off; 0 no longer does)");
        }
    }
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
    e.fix_max_age = millis(section, "localization_max_age_ms", 2000, 1, 60000, "");
    if (section.contains("fix_sources"))
        c.fix_sources = names(section["fix_sources"], "fix_sources");
    if (section.contains("fix_gate")) {
        const auto& g = section["fix_gate"];
        onlyKeys(g,
                 {"sigmas", "sigma_mm", "sigma_fraction", "drift_fraction", "heading_sigma_deg",
                  "heading_drift_deg_per_m"},
                 "fix_gate.");
        auto& f = e.fix_gate;
        f.sigmas = bounded(g, "sigmas", f.sigmas, 1, 10, "fix_gate.", "");
        f.sigma_mm = bounded(g, "sigma_mm", f.sigma_mm, 1, 1000, "fix_gate.", "mm");
        f.sigma_fraction = bounded(g, "sigma_fraction", f.sigma_fraction, 0, 0.1, "fix_gate.", "");
        f.drift_fraction = bounded(g, "drift_fraction", f.drift_fraction, 0, 1, "fix_gate.", "");
        f.heading_sigma_deg =
            bounded(g, "heading_sigma_deg", f.heading_sigma_deg, 0.1, 60, "fix_gate.", "deg");
        f.heading_drift_deg_per_m = bounded(g, "heading_drift_deg_per_m", f.heading_drift_deg_per_m,
                                            0, 180, "fix_gate.", "deg/m");
    }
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
        // Counts per mm: at least one count per 10 mm, so a count is a distance the
        // odometry and the encoder-jump check can work with (1e-300 is no encoder).
        c.simulation.counts_per_mm =
            bounded(s, "counts_per_mm", 20, 0.1, 10000, "simulation.", "counts/mm");
        try {
            c.simulation.truth.validate();
        } catch (const std::exception& ex) {
            throw std::invalid_argument(std::string("mobility config: simulation: ") + ex.what());
        }
    }
    if (section.contains("can")) {
        const auto& s = section["can"];
        onlyKeys(s, {"interface", "counts_per_mm", "max_belt_speed_mm_s"}, "can.");
        if (s.contains("interface")) {
            if (!s["interface"].is_string())
                throw std::invalid_argument("mobility config: can.interface must be text");
            c.can.interface = s["interface"].get<std::string>();
        }
        c.can.counts_per_mm = bounded(s, "counts_per_mm", 20, 0.1, 10000, "can.", "counts/mm");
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
