#include "rosa/mobility_protocol/limits.h"

#include <cmath>
#include <sstream>

#include "rosa/mobility_protocol/types.h"

namespace rosa::mobility::limits {

std::string outOfRange(const char* name, double value, double max, const char* unit) {
    if (std::isfinite(value) && std::abs(value) <= max)
        return {};
    std::ostringstream s;
    s << name << " is " << value << ": it must be a finite number within +-" << max << " " << unit;
    return s.str();
}

std::string poseProblem(double x_mm, double y_mm, std::optional<double> heading_rad) {
    if (auto r = outOfRange("x_mm", x_mm, kMaxCoordinate_mm, "mm of the site origin"); !r.empty())
        return r;
    if (auto r = outOfRange("y_mm", y_mm, kMaxCoordinate_mm, "mm of the site origin"); !r.empty())
        return r;
    if (heading_rad)
        return outOfRange("heading_deg", radToDeg(*heading_rad), kMaxHeading_deg, "deg");
    return {};
}

}  // namespace rosa::mobility::limits
