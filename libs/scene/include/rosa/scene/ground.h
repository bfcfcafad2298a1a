#pragma once
// The ground of the simulated site, one formula for every simulated camera: the lander
// cameras (Renderer) and the rover's own camera (RoverCameraRenderer, which rosad's
// simulated camera serves) shade the same regolith at the same site point, so what the
// rover sees under its tracks is what the lander sees there. Site frame, millimetres.

#include <cmath>

namespace rosa::scene {

// Beyond this range from a camera the ground is haze (or, for the lander cameras, the
// background): its texture would alias.
inline constexpr double kGroundHazeMm = 60000;

// The ground's smooth texture at a site point, relative to 1 (within -1..1): wavelengths
// of 1.2 m and more, so that the foreshortened ground far away does not alias. `sine` is
// std::sin, or a cheaper table of it where the texture is evaluated for every pixel of
// every frame; the result has its type (double or float).
template <typename Sine>
auto groundTexture(double xMm, double yMm, const Sine& sine) {
    using T = decltype(sine(0.0));
    constexpr double k = 2 * M_PI;
    return T(0.5) * sine(k * xMm / 2300 + 0.8 * sine(k * yMm / 3100)) +
           T(0.3) * sine(k * (0.6 * xMm + 0.8 * yMm) / 1700 + 1.3) +
           T(0.2) * sine(k * (yMm - 0.4 * xMm) / 1200 + 2.1);
}

inline double groundTexture(double xMm, double yMm) {
    return groundTexture(xMm, yMm, [](double a) { return std::sin(a); });
}

// The ground's grey level from its texture: `meanDn` (the camera's exposure of the mean
// regolith) modulated by `contrast` (relative amplitude).
template <typename T>
T groundLevel(T meanDn, T contrast, T texture) {
    return meanDn * (1 + contrast * texture);
}

}  // namespace rosa::scene
