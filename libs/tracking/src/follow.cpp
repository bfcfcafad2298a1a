#include "rosa/tracking/follow.h"

#include <cmath>
#include <stdexcept>

namespace rosa::tracking {

void FollowSettings::validate() const {
    if (!(hfovDeg > 0 && hfovDeg < 180) || !(vfovDeg > 0 && vfovDeg < 180))
        throw std::invalid_argument("the field of view must be between 0 and 180 degrees");
    if (image.width < 2 || image.height < 2 || image.width > 20000 || image.height > 20000)
        throw std::invalid_argument("the image size must be 2..20000 pixels each way");
    if (safeZone.width < 0 || safeZone.height < 0 || safeZone.width > image.width ||
        safeZone.height > image.height)
        throw std::invalid_argument("the safe zone must fit inside the image");
}

FollowStep followStep(cv::Point2d led, const FollowSettings& s) {
    s.validate();
    if (!std::isfinite(led.x) || !std::isfinite(led.y))
        throw std::invalid_argument("the LED position must be finite");
    const double cx = s.image.width / 2.0, cy = s.image.height / 2.0;
    FollowStep step;
    step.insideX = std::abs(led.x - cx) <= s.safeZone.width / 2.0;
    step.insideY = std::abs(led.y - cy) <= s.safeZone.height / 2.0;
    if (!step.insideX)
        step.panMoveDeg = -(led.x - cx) / s.image.width * s.hfovDeg;
    if (!step.insideY)
        step.tiltMoveDeg = -(led.y - cy) / s.image.height * s.vfovDeg;
    return step;
}

}  // namespace rosa::tracking
