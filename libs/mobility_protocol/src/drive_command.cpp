#include "rosa/mobility_protocol/drive_command.h"

#include <cmath>

namespace rosa::mobility {
namespace {

double number(const nlohmann::json& j, const char* field, bool required, double fallback) {
    if (!j.contains(field)) {
        if (required)
            throw InvalidCommand(std::string("drive command needs the field ") + field);
        return fallback;
    }
    if (!j.at(field).is_number())
        throw InvalidCommand(std::string("drive command field ") + field + " must be a number");
    const double v = j.at(field).get<double>();
    if (!std::isfinite(v))
        throw InvalidCommand(std::string("drive command field ") + field + " must be finite");
    return v;
}

struct ModeName {
    DriveMode mode;
    const char* name;
};
constexpr ModeName kModeNames[] = {
    {DriveMode::Basic, "basic"},
    {DriveMode::Straight, "straight"},
    {DriveMode::StraightDistance, "straight_distance"},
    {DriveMode::Turn, "turn"},
    {DriveMode::TurnAngle, "turn_angle"},
    {DriveMode::ArcTo, "arc_to"},
    {DriveMode::FacePoint, "face"},
};

}  // namespace

std::string rangeProblem(const DriveCommand& c) {
    using namespace limits;
    const struct {
        const char* name;
        double value, max;
        const char* unit;
    } fields[] = {
        {"left_mm_s", c.left_mm_s, kMaxSpeed_mm_s, "mm/s"},
        {"right_mm_s", c.right_mm_s, kMaxSpeed_mm_s, "mm/s"},
        {"speed_mm_s", c.speed_mm_s, kMaxSpeed_mm_s, "mm/s"},
        {"distance_mm", c.distance_mm, kMaxDistance_mm, "mm"},
        {"radius_mm", c.radius_mm, kMaxRadius_mm, "mm"},
        {"omega_deg_s", c.omega_deg_s, kMaxOmega_deg_s, "deg/s"},
        {"angle_deg", c.angle_deg, kMaxAngle_deg, "deg"},
        {"x_mm", c.x_mm, kMaxCoordinate_mm, "mm of the site origin"},
        {"y_mm", c.y_mm, kMaxCoordinate_mm, "mm of the site origin"},
        {"radius_mm", c.face_radius_mm.value_or(0.0), kMaxRadius_mm, "mm"},
    };
    for (const auto& f : fields)
        if (auto r = outOfRange(f.name, f.value, f.max, f.unit); !r.empty())
            return r;
    return {};
}

const char* toString(DriveMode mode) {
    for (const auto& m : kModeNames)
        if (m.mode == mode)
            return m.name;
    return "unknown";
}

DriveCommand driveCommandFromJson(const nlohmann::json& j) {
    if (!j.is_object())
        throw InvalidCommand("drive command must be a JSON object");
    if (!j.contains("mode") || !j.at("mode").is_string())
        throw InvalidCommand(
            "drive command needs a \"mode\": basic, straight, straight_distance, turn, "
            "turn_angle, arc_to or face");
    const std::string name = j.at("mode").get<std::string>();
    DriveCommand c;
    bool found = false;
    for (const auto& m : kModeNames)
        if (name == m.name) {
            c.mode = m.mode;
            found = true;
        }
    if (!found)
        throw InvalidCommand("unknown drive mode \"" + name + "\"");
    switch (c.mode) {
        case DriveMode::Basic:
            c.left_mm_s = number(j, "left_mm_s", true, 0);
            c.right_mm_s = number(j, "right_mm_s", true, 0);
            break;
        case DriveMode::Straight:
            c.speed_mm_s = number(j, "speed_mm_s", true, 0);
            break;
        case DriveMode::StraightDistance:
            c.speed_mm_s = number(j, "speed_mm_s", true, 0);
            c.distance_mm = number(j, "distance_mm", true, 0);
            break;
        case DriveMode::TurnAngle:
            c.angle_deg = number(j, "angle_deg", true, 0);
            [[fallthrough]];
        case DriveMode::Turn:
            c.radius_mm = number(j, "radius_mm", true, 0);
            c.omega_deg_s = number(j, "omega_deg_s", true, 0);
            break;
        case DriveMode::FacePoint:
            if (j.contains("radius_mm") && !j.at("radius_mm").is_null())
                c.face_radius_mm = number(j, "radius_mm", true, 0);
            if (j.contains("tail_first")) {
                if (!j.at("tail_first").is_boolean())
                    throw InvalidCommand("drive command field tail_first must be true or false");
                c.tail_first = j.at("tail_first").get<bool>();
            }
            c.omega_deg_s = number(j, "omega_deg_s", false, DriveCommand::kDefaultFaceOmega_deg_s);
            [[fallthrough]];
        case DriveMode::ArcTo:
            c.x_mm = number(j, "x_mm", true, 0);
            c.y_mm = number(j, "y_mm", true, 0);
            c.speed_mm_s = number(j, "speed_mm_s", false, DriveCommand::kDefaultCruise_mm_s);
            break;
    }
    if (auto r = rangeProblem(c); !r.empty())
        throw InvalidCommand("drive command field " + r);
    return c;
}

nlohmann::json toJson(const DriveCommand& c) {
    nlohmann::json j{{"mode", toString(c.mode)}};
    switch (c.mode) {
        case DriveMode::Basic:
            j["left_mm_s"] = c.left_mm_s;
            j["right_mm_s"] = c.right_mm_s;
            break;
        case DriveMode::Straight:
            j["speed_mm_s"] = c.speed_mm_s;
            break;
        case DriveMode::StraightDistance:
            j["speed_mm_s"] = c.speed_mm_s;
            j["distance_mm"] = c.distance_mm;
            break;
        case DriveMode::TurnAngle:
            j["angle_deg"] = c.angle_deg;
            [[fallthrough]];
        case DriveMode::Turn:
            j["radius_mm"] = c.radius_mm;
            j["omega_deg_s"] = c.omega_deg_s;
            break;
        case DriveMode::FacePoint:
            if (c.face_radius_mm)
                j["radius_mm"] = *c.face_radius_mm;
            j["tail_first"] = c.tail_first;
            j["omega_deg_s"] = c.omega_deg_s;
            [[fallthrough]];
        case DriveMode::ArcTo:
            j["x_mm"] = c.x_mm;
            j["y_mm"] = c.y_mm;
            j["speed_mm_s"] = c.speed_mm_s;
            break;
    }
    return j;
}

}  // namespace rosa::mobility
