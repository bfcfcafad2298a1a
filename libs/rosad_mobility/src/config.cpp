#include <cmath>
#include <set>
#include <stdexcept>

#include "rosa/rosad/mobility_module_config.h"

namespace rosa::rosad {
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

Duration millis(double ms) {
    return std::chrono::microseconds(std::llround(ms * 1000.0));
}

}  // namespace

MobilityModuleConfig parseMobilityConfig(const json& section) {
    MobilityModuleConfig c;
    if (section.is_null())
        return c;
    onlyKeys(section,
             {"enabled", "parameters", "accelerations", "status_period_ms", "watchdog_timeout_ms",
              "tether_reach_mm", "lander_x_mm", "lander_y_mm", "start", "max_track_speed_mm_s",
              "arrival_tolerance_mm", "localization_max_age_ms", "simulation", "can"},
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
    if (!(e.geofence.reach_mm > 0))
        throw std::invalid_argument("mobility config: tether_reach_mm must be positive");
    e.geofence.centre_x_mm = number(section, "lander_x_mm", 0, "");
    e.geofence.centre_y_mm = number(section, "lander_y_mm", 0, "");
    e.limits.max_track_speed_mm_s = number(section, "max_track_speed_mm_s", 300, "");
    if (!(e.limits.max_track_speed_mm_s > 0))
        throw std::invalid_argument("mobility config: max_track_speed_mm_s must be positive");
    e.limits.arrival_tolerance_mm = number(section, "arrival_tolerance_mm", 20, "");
    if (!(e.limits.arrival_tolerance_mm > 0))
        throw std::invalid_argument("mobility config: arrival_tolerance_mm must be positive");
    e.fix_max_age = millis(number(section, "localization_max_age_ms", 2000, ""));
    if (section.contains("start")) {
        const auto& s = section["start"];
        onlyKeys(s, {"x_mm", "y_mm", "heading_deg"}, "start.");
        e.start = {number(s, "x_mm", 0, "start."), number(s, "y_mm", 0, "start."),
                   mobility::degToRad(number(s, "heading_deg", 90, "start."))};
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
        c.simulation.speed_noise = number(s, "speed_noise", 0.01, "simulation.");
        c.simulation.seed = static_cast<unsigned>(number(s, "seed", 1, "simulation."));
        c.simulation.counts_per_mm = number(s, "counts_per_mm", 20, "simulation.");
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
        c.can.max_belt_speed_mm_s = number(s, "max_belt_speed_mm_s", 300, "can.");
    }
    return c;
}

}  // namespace rosa::rosad
