#pragma once
// The rover's marker board: three LEDs on its forward axis, rear to front (thesis 3.3:
// middle-rear 80 mm, middle-front 170 mm, the front LED forward). One type for the board's
// driver, the capture sets and the localizer.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace rosa {

enum class Led : std::uint8_t { Rear = 0, Middle = 1, Front = 2 };
inline constexpr std::array<Led, 3> kAllLeds{Led::Rear, Led::Middle, Led::Front};
inline constexpr std::size_t kLedCount = kAllLeds.size();

// "rear", "middle", "front" (command lines, JSON, file names, logs).
const char* ledName(Led led);
// Accepts the names in any case; std::invalid_argument naming the text otherwise.
Led parseLedName(std::string_view text);
// Where the LED sits along the rover's forward axis from the middle LED, mm.
double ledOffsetMm(Led led);

}  // namespace rosa
