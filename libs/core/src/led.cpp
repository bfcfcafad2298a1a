#include "rosa/core/led.h"

#include <cctype>
#include <stdexcept>
#include <string>

namespace rosa {

const char* ledName(Led led) {
    switch (led) {
        case Led::Rear:
            return "rear";
        case Led::Middle:
            return "middle";
        case Led::Front:
            return "front";
    }
    return "?";
}

Led parseLedName(std::string_view text) {
    std::string lower;
    for (char c : text) {
        lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    for (Led led : kAllLeds) {
        if (lower == ledName(led)) {
            return led;
        }
    }
    throw std::invalid_argument("unknown LED \"" + std::string(text) +
                                "\": expected rear, middle or front");
}

double ledOffsetMm(Led led) {
    switch (led) {
        case Led::Rear:
            return -80.0;
        case Led::Middle:
            return 0.0;
        case Led::Front:
            return 170.0;
    }
    return 0.0;
}

}  // namespace rosa
