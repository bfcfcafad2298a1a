#include "rosa/mission/routes.h"

#include <cmath>
#include <stdexcept>

namespace rosa::mission {

namespace {

constexpr double kPi = 3.14159265358979323846;

// A point `rangeMm` from the lander at bearing `bearingDeg` (counter-clockwise from +X).
Stop at(double rangeMm, double bearingDeg, std::string label) {
    const double b = bearingDeg * kPi / 180.0;
    return {rangeMm * std::cos(b), rangeMm * std::sin(b), std::move(label)};
}

// Table 5's points on the middle line: every 0.5 m from 1 m to 4 m, then every metre to 13.
std::vector<double> tableFiveRanges() {
    std::vector<double> r;
    for (double d = 1000; d <= 4000; d += 500)
        r.push_back(d);
    for (double d = 5000; d <= 13000; d += 1000)
        r.push_back(d);
    return r;
}

}  // namespace

std::vector<std::string> routeNames() {
    return {"line", "route1", "route2", "short"};
}

Route routeByName(const std::string& name) {
    Route route;
    route.name = name;
    route.startXMm = -700;
    route.startYMm = 0;
    route.startHeadingDeg = 180;  // facing away from the lander
    int n = 1;
    if (name == "line") {
        route.description = "16 stops straight ahead of the lander, 1 m to 13 m (Table 5)";
        for (double d : tableFiveRanges())
            route.stops.push_back(at(d, 180, std::to_string(n++)));
    } else if (name == "short") {
        route.description = "3 stops straight ahead, 1.5 m to 2.5 m (the CI mission)";
        route.startXMm = -1200;
        for (double d : {1500.0, 2000.0, 2500.0})
            route.stops.push_back(at(d, 180, std::to_string(n++)));
    } else if (name == "route1") {
        // Section 6.4: straight away to the edge of the tracking area (13 m), then along the
        // lobby's wall round the sector to the rear of the lander, until the pan limit
        // (160 deg) is reached. 13 stops out, 11 round at 12 m, bearing 180 -> 20 deg
        // (pan 0 -> -160 deg), the last one on the limit.
        route.description =
            "24 stops: out to 13 m, then round the sector at 12 m to the rear (pan -160)";
        for (double d = 1000; d <= 13000; d += 1000)
            route.stops.push_back(at(d, 180, std::to_string(n++)));
        for (int k = 1; k <= 11; ++k)
            route.stops.push_back(at(12000, 180 - k * 16.0, std::to_string(n++)));
    } else if (name == "route2") {
        // Section 6.4: inside route 1, across towards the other side of the lobby.
        route.description =
            "13 stops inside route 1, across to the other side (bearing 180 -> 300)";
        route.startXMm = -1500;
        for (int k = 0; k < 13; ++k) {
            const double range = 3000 + 400.0 * k;                                 // 3 m -> 7.8 m
            route.stops.push_back(at(range, 185 + k * 9.0, std::to_string(n++)));  // 185 -> 293
        }
    } else {
        std::string known;
        for (const auto& r : routeNames())
            known += (known.empty() ? "" : ", ") + r;
        throw std::invalid_argument("no route \"" + name + "\" (known: " + known + ")");
    }
    return route;
}

}  // namespace rosa::mission
