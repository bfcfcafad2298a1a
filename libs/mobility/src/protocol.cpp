#include "rosa/mobility/protocol.h"

#include <cmath>

namespace rosa::mobility::protocol {
namespace {

double round2(double v) {
    return std::round(v * 100.0) / 100.0;
}

}  // namespace

nlohmann::json statusToJson(const EngineStatus& s, const Geofence& g) {
    nlohmann::json j{
        {"x_mm", round2(s.pose.x_mm)},
        {"y_mm", round2(s.pose.y_mm)},
        {"heading_deg", round2(radToDeg(s.pose.heading_rad))},
        {"left_speed_mm_s", round2(s.track_speeds.left_mm_s)},
        {"right_speed_mm_s", round2(s.track_speeds.right_mm_s)},
        {"speed_mm_s", round2(s.speed_mm_s)},
        {"average_speed_mm_s", round2(s.average_speed_mm_s)},
        {"state", toString(s.state)},
        {"mode", s.mode ? nlohmann::json(toString(*s.mode)) : nlohmann::json()},
        {"command_id", s.command_id ? nlohmann::json(*s.command_id) : nlohmann::json()},
        {"target", s.target ? nlohmann::json{{"x_mm", s.target->first}, {"y_mm", s.target->second}}
                            : nlohmann::json()},
        {"position_source", s.position_source},
        {"position_uncertainty_mm", round2(s.position_uncertainty_mm)},
        {"driven_since_fix_mm", round2(s.driven_since_fix_mm)},
        {"relocalize_armed", s.relocalize_armed},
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

}  // namespace rosa::mobility::protocol
