#pragma once
// Camera worlds shared by the tests. Header-only, for tests that link rosa::camera.

#include "rosa/camera/simulated_camera.h"

namespace rosa::testing {

// The rover at `pose` seen with the head at `ptu`, only its middle LED lit (when `lit`) at
// `intensity`.
inline camera::WorldState middleLedWorld(const scene::RoverPose& pose, const frames::PtuAngles& ptu,
                                         bool lit, double intensity) {
    camera::WorldState s;
    s.roverPresent = true;
    s.rover = pose;
    s.ptu = ptu;
    s.leds[Led::Middle] = {lit, intensity};
    return s;
}

}  // namespace rosa::testing
