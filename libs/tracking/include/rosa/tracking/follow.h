#pragma once
// The PTU follow step (thesis 5.2, with the sign that item 9 of the seed notes gives): when
// the middle LED lies outside the safe zone at the centre of the left image, each axis
// outside it moves by -(x - cx) / width * m (pan) and -(y - cy) / height * n (tilt)
// degrees, m and n the camera's field of view. The thesis's recorded steps fit m = 45,
// n = 35.

#include <opencv2/core.hpp>

namespace rosa::tracking {

struct FollowSettings {
    double hfovDeg = 45.0;
    double vfovDeg = 35.0;
    cv::Size image{640, 480};
    cv::Size safeZone{100, 80};  // centred; its edges count as inside
    // Throws std::invalid_argument naming the bad value.
    void validate() const;
};

struct FollowStep {
    double panMoveDeg = 0;   // 0 when x is inside the zone
    double tiltMoveDeg = 0;  // 0 when y is inside the zone
    bool insideX = true;
    bool insideY = true;
    bool inside() const { return insideX && insideY; }
};

// Throws std::invalid_argument for a non-finite point or bad settings.
FollowStep followStep(cv::Point2d led, const FollowSettings& settings = {});

}  // namespace rosa::tracking
