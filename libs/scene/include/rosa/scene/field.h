#pragma once
// The "field" world: a simulated lander that differs from the nominal model the way a real
// one does (docs/simulation.md: each effect, its size and where the size comes from). A
// `FieldEffects` names the effects, each switchable and sized, and a seed; `drawFieldWorld`
// draws, once per world, what the hardware is really like (`FieldWorld`): the cameras'
// intrinsics and pose, the PTU's axis offset and encoder zeros, each webcam's sensor gain
// and frame-delivery faults, where the LEDs really sit on the board. The renderer, the
// simulated cameras and the PTU simulator apply it; the localizer never sees it.
// The nominal world is a world without a FieldWorld: nothing here touches it.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "rosa/calib/calibration.h"

namespace rosa::scene {

struct FieldEffects {
    std::uint64_t seed = 1;

    // Lander cameras off their nominal intrinsics: Table 3's 1-sigma (left column for both
    // cameras: the right column repeats Table 1 in part, seed erratum 6).
    bool cameraIntrinsics = true;
    double fxSigmaPx = 2.59, fySigmaPx = 2.61, oxSigmaPx = 4.12, oySigmaPx = 2.86;
    // ... and off their nominal pose (the left camera on the PTU, the right camera against
    // the left): the angles Table 3's principal-point sigma subtends, the depth its focal
    // sigma gives at the calibration's range (docs/simulation.md).
    bool cameraPose = true;
    double poseRotationSigmaDeg[3] = {0.211, 0.304, 0.211};  // about camera x, y, z
    double mountTranslationSigmaMm = 3.9;                    // left camera on the PTU
    double stereoTranslationSigmaMm = 1.3;                   // right camera vs the left

    // PTU: the tilt axis does not meet the pan axis (offset along the panned X, and along
    // Z), and the encoders' zeros are off the nominal zero.
    bool ptuAxisOffset = true;
    double axisOffsetSigmaMm = 2.0;
    bool encoderZero = true;
    double encoderZeroSigmaDeg = 0.05;

    // Webcams (SPC900NC-like, each camera its own draw where it is a draw).
    bool sensor = true;        // gain and noise
    double gainSigma = 0.10;   // relative sigma of each camera's gain
    double readNoiseDn = 2.0;  // the nominal world's 1.0
    bool compression = true;   // JPEG round trip (the camera's compressed stream)
    int jpegQuality = 75;      // 1..100
    bool motionBlur = true;    // the image smeared by the PTU's motion over the exposure
    bool lateFrames = true;    // some frames arrive late (USB, the driver)
    double lateProbability = 0.05;
    double lateMaxFrames = 1.5;  // up to this many periods late, uniform
    bool droppedFrames = true;   // some frames never arrive
    double dropProbability = 0.02;
    bool timestampJitter = true;     // the frame's reported time is off its true one
    double timestampJitterMs = 1.0;  // sigma, clipped at 3 sigma

    // The rover's LEDs off where the marker board's layout says, each axis uniform +-.
    bool ledPlacement = true;
    double ledPlacementMm = 2.0;

    // Every effect off (a field world that is nominal): tests switch on one at a time.
    static FieldEffects none(std::uint64_t seed = 1);
    // The names of the effects that are on, in a fixed order ("camera_intrinsics", ...).
    std::vector<std::string> enabled() const;
    // Every effect's name, in that order.
    static std::vector<std::string> names();
    // Switches the named effect; std::invalid_argument naming it (and the known names) if
    // there is no such effect.
    void set(const std::string& name, bool on);
    // Throws std::invalid_argument naming the first size out of its range.
    void validate() const;
};

// What one simulated webcam does beyond the nominal camera (applied by
// camera::SimulatedCamera). All off by default: the nominal camera.
struct WebcamEffects {
    std::uint64_t seed = 1;
    int jpegQuality = 0;  // 0: no compression
    bool motionBlur = false;
    double lateProbability = 0, lateMaxFrames = 0;
    double dropProbability = 0;
    double timestampJitterMs = 0;

    bool any() const {
        return jpegQuality > 0 || motionBlur || lateProbability > 0 || dropProbability > 0 ||
               timestampJitterMs > 0;
    }
    // Drawn per frame from the seed and the frame's number: the same frame, the same fate.
    bool dropped(std::uint64_t frame) const;
    double latenessFrames(std::uint64_t frame) const;  // 0 or (0, lateMaxFrames]
    double jitterMs(std::uint64_t frame) const;        // N(0, sigma) clipped at 3 sigma
};

// The lander head and the rover as built, what the renderer draws (beyond the calibration
// it images through). Zero: the nominal chain.
struct AsBuilt {
    // Where the tilt axis passes, from the pan axis's rotation centre, in the panned frame
    // (before tilt), mm: x makes the axes non-intersecting, z moves the centre up.
    Eigen::Vector3d tiltAxisOffsetMm = Eigen::Vector3d::Zero();
    // Each LED's offset from its nominal place, in the rover frame (forward, left, up), mm.
    std::array<Eigen::Vector3d, 3> ledOffsetMm{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                               Eigen::Vector3d::Zero()};
    // Each camera's (left, right) gain on the nominal signal; shot noise grows with it.
    std::array<double, 2> gain{1.0, 1.0};
    // Each camera's read noise sigma, grey levels; negative: the realism's.
    double readNoiseDn = -1;
};

struct FieldWorld {
    FieldEffects effects;
    calib::Calibration nominal;  // what the world was drawn from (the localizer's file)
    // The cameras as built: the nominal calibration with its intrinsics, the left camera's
    // mount (R1, T1) and the stereo extrinsics perturbed. The renderer images through this;
    // the localizer keeps the nominal file.
    calib::Calibration cameras;
    AsBuilt asBuilt;
    // The PTU's encoder zeros: the physical angle at encoder position 0, deg.
    double panZeroDeg = 0, tiltZeroDeg = 0;
    WebcamEffects left, right;
};

// Draws the world once from effects.seed (validated first). Same seed, same world; each
// effect draws from its own stream, so switching one off leaves the others' draws alone.
FieldWorld drawFieldWorld(const calib::Calibration& nominal, const FieldEffects& effects);

// For reports: the effects that are on with their sizes, and what was drawn.
nlohmann::json toJson(const FieldEffects& effects);
nlohmann::json toJson(const FieldWorld& world);

}  // namespace rosa::scene
