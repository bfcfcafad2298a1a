#pragma once
// A stereo fix as it travels: the Localization message (major rosa::msg::Localization,
// minor 1) in the site frame, the lander's base frame (docs/site-frame.md).

#include <optional>

#include <nlohmann/json.hpp>

#include "rosa/hub/client.h"
#include "rosa/stereo/localizer.h"

namespace rosa::tracking {

inline constexpr std::uint16_t kFixMinor = 1;

// {"frame": "site", "x_mm", "y_mm", "z_mm", "heading_deg" (when two LEDs were found),
//  "inclination_deg", "residual_px", "time_ms", "age_ms" (how long before now the middle
//  LED's frames were exposed, when `exposedAt` is given)}. Throws std::invalid_argument when the
// localization holds no position or a non-finite value.
nlohmann::json fixToJson(const stereo::Localization& localization, double timeMs,
                         std::optional<double> ageMs = std::nullopt);

// Publishes the fix; false when the hub did not take it.
bool publishFix(hub::Client& hub, const stereo::Localization& localization, double timeMs,
                std::optional<double> ageMs = std::nullopt);

}  // namespace rosa::tracking
