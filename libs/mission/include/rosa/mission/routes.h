#pragma once
// The routes a mission drives (docs/tracking.md, "Routes"), in the site frame: the lander
// at the origin, "ahead of the lander" along -X (where the cameras look at pan 0).

#include <string>
#include <vector>

namespace rosa::mission {

struct Stop {
    double xMm = 0, yMm = 0;
    std::string label;  // "1", "2", ... as the thesis numbers its points
};

struct Route {
    std::string name;
    std::string description;
    double startXMm = 0, startYMm = 0, startHeadingDeg = 180;
    std::vector<Stop> stops;
};

// "line" (Table 5: 16 stops straight ahead, 1 m to 13 m), "route1" (24 stops: out to the
// edge, then round the sector to the rear, as section 6.4 tells it), "route2" (13 stops
// inside route 1, across to the other side), and "short" (3 stops, 1.5-2.5 m, for CI).
// std::invalid_argument naming the known routes otherwise.
Route routeByName(const std::string& name);
std::vector<std::string> routeNames();

}  // namespace rosa::mission
