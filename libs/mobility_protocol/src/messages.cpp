#include "rosa/mobility_protocol/messages.h"

#include "rosa/mobility_protocol/limits.h"

#include <cmath>
#include <stdexcept>

namespace rosa::mobility::protocol {
namespace {

double field(const nlohmann::json& j, const char* name) {
    if (!j.contains(name) || !j.at(name).is_number())
        throw std::invalid_argument(std::string("mobility status lacks the number ") + name);
    return j.at(name).get<double>();
}

std::string text(const nlohmann::json& j, const char* name) {
    if (!j.contains(name) || j.at(name).is_null())
        return {};
    if (!j.at(name).is_string())
        throw std::invalid_argument(std::string("mobility document field ") + name +
                                    " must be text");
    return j.at(name).get<std::string>();
}

}  // namespace

const char* commandName(std::uint16_t minor) {
    switch (minor) {
        case Start:
            return "start";
        case Stop:
            return "stop";
        case Drive:
            return "drive";
        case SetParameters:
            return "set_parameters";
        case SetAccelerations:
            return "set_accelerations";
        case GetConfig:
            return "get_config";
        case SetPose:
            return "set_pose";
        case Relocalize:
            return "relocalize";
    }
    return "unknown";
}

const char* replyName(std::uint16_t minor) {
    switch (minor) {
        case Accepted:
            return "accepted";
        case Refused:
            return "refused";
        case Done:
            return "done";
        case Stopped:
            return "stopped";
        case Config:
            return "config";
    }
    return "unknown";
}

Status statusFromJson(const nlohmann::json& j) {
    if (!j.is_object())
        throw std::invalid_argument("mobility status must be a JSON object");
    Status s;
    s.pose = {field(j, "x_mm"), field(j, "y_mm"), degToRad(field(j, "heading_deg"))};
    s.track_speeds = {field(j, "left_speed_mm_s"), field(j, "right_speed_mm_s")};
    s.speed_mm_s = field(j, "speed_mm_s");
    s.average_speed_mm_s = j.value("average_speed_mm_s", 0.0);
    s.state = text(j, "state");
    if (s.state.empty())
        throw std::invalid_argument("mobility status lacks the state");
    s.mode = text(j, "mode");
    if (j.contains("command_id") && j.at("command_id").is_number_unsigned())
        s.command_id = j.at("command_id").get<std::uint64_t>();
    if (j.contains("target") && j.at("target").is_object())
        s.target = std::make_pair(field(j.at("target"), "x_mm"), field(j.at("target"), "y_mm"));
    s.position_source = text(j, "position_source");
    s.distance_from_lander_mm = j.value("distance_from_lander_mm", 0.0);
    if (j.contains("tether") && j.at("tether").is_object()) {
        const auto& t = j.at("tether");
        s.geofence = {field(t, "centre_x_mm"), field(t, "centre_y_mm"), field(t, "reach_mm")};
    }
    s.last_stop_reason = text(j, "last_stop_reason");
    s.fault = text(j, "fault");
    return s;
}

Reply replyFromJson(std::uint16_t minor, const nlohmann::json& j) {
    if (!j.is_object())
        throw std::invalid_argument("mobility reply must be a JSON object");
    Reply r;
    r.minor = minor;
    r.to = text(j, "to");
    if (j.contains("command_id") && j.at("command_id").is_number_unsigned())
        r.command_id = j.at("command_id").get<std::uint64_t>();
    r.command = text(j, "command");
    r.reason = text(j, "reason");
    r.body = j;
    return r;
}

RoverConfig configFromJson(const nlohmann::json& j) {
    if (!j.is_object())
        throw std::invalid_argument("mobility config must be a JSON object");
    if (!j.contains("parameters") || !j.contains("accelerations"))
        throw std::invalid_argument("mobility config lacks parameters or accelerations");
    RoverConfig c;
    c.parameters = parametersFromJson(j.at("parameters"));
    c.accelerations = accelerationsFromJson(j.at("accelerations"));
    if (j.contains("geofence") && j.at("geofence").is_object()) {
        const auto& g = j.at("geofence");
        c.geofence = {g.value("centre_x_mm", 0.0), g.value("centre_y_mm", 0.0),
                      g.value("reach_mm", Geofence{}.reach_mm)};
    }
    if (j.contains("watchdog_timeout_ms") && j.at("watchdog_timeout_ms").is_number_unsigned())
        c.watchdog_timeout_ms = j.at("watchdog_timeout_ms").get<std::uint64_t>();
    c.watchdog_off = j.contains("watchdog_timeout_ms") && j.at("watchdog_timeout_ms") == "off";
    return c;
}

LocalizationFix localizationFromJson(const nlohmann::json& j) {
    using limits::kMaxCoordinate_mm;
    if (!j.is_object())
        throw std::invalid_argument("a localization fix must be a JSON object");
    // A number within +-max; absent is nullopt unless required.
    auto number = [](const nlohmann::json& o, const char* name, double max, const char* unit,
                     bool required) -> std::optional<double> {
        if (!o.contains(name) || (!required && o.at(name).is_null())) {
            if (required)
                throw std::invalid_argument(std::string("a localization fix needs ") + name);
            return std::nullopt;
        }
        if (!o.at(name).is_number())
            throw std::invalid_argument(std::string("localization field ") + name +
                                        " must be a number");
        const double v = o.at(name).get<double>();
        if (auto r = limits::outOfRange(name, v, max, unit); !r.empty())
            throw std::invalid_argument("localization field " + r);
        return v;
    };
    LocalizationFix f;
    std::optional<double> heading_deg;
    if (j.contains("rover")) {
        const auto& r = j.at("rover");
        if (!r.is_object() || !r.contains("base_mm") || !r.at("base_mm").is_array() ||
            r.at("base_mm").size() != 3)
            throw std::invalid_argument("localization field rover.base_mm must be [x, y, z]");
        const nlohmann::json xyz{{"x_mm", r.at("base_mm")[0]},
                                 {"y_mm", r.at("base_mm")[1]},
                                 {"z_mm", r.at("base_mm")[2]}};
        f.x_mm = *number(xyz, "x_mm", kMaxCoordinate_mm, "mm", true);
        f.y_mm = *number(xyz, "y_mm", kMaxCoordinate_mm, "mm", true);
        f.z_mm = number(xyz, "z_mm", kMaxCoordinate_mm, "mm", true);
        heading_deg = number(r, "heading_deg", limits::kMaxHeading_deg, "deg", false);
    } else {
        if (j.contains("frame")) {
            if (!j.at("frame").is_string() || j.at("frame").get<std::string>() != "site")
                throw std::invalid_argument("localization frame is " + j.at("frame").dump() +
                                            ": only \"site\" (the lander's base frame) is taken");
        }
        f.x_mm = *number(j, "x_mm", kMaxCoordinate_mm, "mm", true);
        f.y_mm = *number(j, "y_mm", kMaxCoordinate_mm, "mm", true);
        f.z_mm = number(j, "z_mm", kMaxCoordinate_mm, "mm", false);
        heading_deg = number(j, "heading_deg", limits::kMaxHeading_deg, "deg", false);
        f.time_ms = number(j, "time_ms", 1e18, "ms", false);
        f.age_ms = number(j, "age_ms", 10000.0, "ms", false);
        if (f.age_ms && *f.age_ms < 0)
            throw std::invalid_argument("localization field age_ms must not be negative");
        f.residual_px = number(j, "residual_px", limits::kMaxResidual_px, "px", false);
        (void)number(j, "inclination_deg", 180.0, "deg", false);  // sent by the tracker, unused
        if (f.time_ms && *f.time_ms < 0)
            throw std::invalid_argument("localization field time_ms must not be negative");
        if (f.residual_px && *f.residual_px < 0)
            throw std::invalid_argument("localization field residual_px must not be negative");
    }
    if (heading_deg)
        f.heading_rad = wrapAngle(degToRad(*heading_deg));
    return f;
}

}  // namespace rosa::mobility::protocol
