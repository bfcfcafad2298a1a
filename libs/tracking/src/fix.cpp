#include "rosa/tracking/fix.h"

#include <cmath>
#include <stdexcept>

#include "rosa/core/message_types.h"

namespace rosa::tracking {

nlohmann::json fixToJson(const stereo::Localization& localization, double timeMs,
                         std::optional<double> ageMs) {
    if (!localization.positionOk)
        throw std::invalid_argument("no fix: the middle LED was not localized");
    const Eigen::Vector3d& p = localization.roverBaseMm;
    if (!p.allFinite())
        throw std::invalid_argument("no fix: the position is not finite");
    nlohmann::json fix{
        {"frame", "site"}, {"x_mm", p.x()}, {"y_mm", p.y()}, {"z_mm", p.z()}, {"time_ms", timeMs}};
    if (ageMs) {
        if (!(*ageMs >= 0 && *ageMs <= 10000))
            throw std::invalid_argument("no fix: its age must be 0..10000 ms");
        fix["age_ms"] = *ageMs;
    }
    auto middle = localization.leds.find(rosa::Led::Middle);
    if (middle != localization.leds.end())
        fix["residual_px"] = middle->second.residualPx;
    if (localization.attitude && std::isfinite(localization.attitude->headingDeg)) {
        fix["heading_deg"] = localization.attitude->headingDeg;
        fix["inclination_deg"] = localization.attitude->inclinationDeg;
    }
    return fix;
}

bool publishFix(hub::Client& hub, const stereo::Localization& localization, double timeMs,
                std::optional<double> ageMs) {
    const nlohmann::json fix = fixToJson(localization, timeMs, ageMs);
    return hub.publish(msg::Localization, kFixMinor, hub::Message::bytes(fix.dump()));
}

}  // namespace rosa::tracking
