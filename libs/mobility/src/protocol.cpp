#include "rosa/mobility/protocol.h"

#include <cmath>
#include <stdexcept>

namespace rosa::mobility::protocol {
namespace {

double round2(double v) {
    return std::round(v * 100.0) / 100.0;
}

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

nlohmann::json statusToJson(const EngineStatus& s, const Geofence& g) {
    nlohmann::json j{
        {"x_mm", round2(s.pose.x_mm)},
        {"y_mm", round2(s.pose.y_mm)},
        {"heading_deg", round2(radToDeg(s.pose.heading_rad))},
        {"left_speed_mm_s", round2(s.track_speeds.left_mm_s)},
        {"right_speed_mm_s", round2(s.track_speeds.right_mm_s)},
        {"speed_mm_s", round2(s.speed_mm_s)},
        {"average_speed_mm_s", round2(s.average_speed_mm_s)},
        {"state", s.state},
        {"mode", s.mode ? nlohmann::json(toString(*s.mode)) : nlohmann::json()},
        {"command_id", s.command_id ? nlohmann::json(*s.command_id) : nlohmann::json()},
        {"target", s.target ? nlohmann::json{{"x_mm", s.target->first}, {"y_mm", s.target->second}}
                            : nlohmann::json()},
        {"position_source", s.position_source},
        {"distance_from_lander_mm", round2(s.distance_from_lander_mm)},
        {"tether",
         {{"centre_x_mm", g.centre_x_mm},
          {"centre_y_mm", g.centre_y_mm},
          {"reach_mm", g.reach_mm}}},
        {"last_stop_reason", s.last_stop_reason},
        {"fault", s.fault},
    };
    return j;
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

std::optional<Pose> localizationFromJson(const nlohmann::json& j) {
    if (!j.is_object())
        return std::nullopt;
    auto finite = [](const nlohmann::json& v) {
        return v.is_number() && std::isfinite(v.get<double>());
    };
    if (j.contains("x_mm") && j.contains("y_mm") && j.contains("heading_deg")) {
        if (!finite(j["x_mm"]) || !finite(j["y_mm"]) || !finite(j["heading_deg"]))
            return std::nullopt;
        return Pose{j["x_mm"].get<double>(), j["y_mm"].get<double>(),
                    wrapAngle(degToRad(j["heading_deg"].get<double>()))};
    }
    if (j.contains("rover") && j["rover"].is_object()) {
        const auto& r = j["rover"];
        if (!r.contains("base_mm") || !r["base_mm"].is_array() || r["base_mm"].size() < 2 ||
            !r.contains("heading_deg"))
            return std::nullopt;
        if (!finite(r["base_mm"][0]) || !finite(r["base_mm"][1]) || !finite(r["heading_deg"]))
            return std::nullopt;
        return Pose{r["base_mm"][0].get<double>(), r["base_mm"][1].get<double>(),
                    wrapAngle(degToRad(r["heading_deg"].get<double>()))};
    }
    return std::nullopt;
}

}  // namespace rosa::mobility::protocol
