#pragma once
// The simulated lander cameras: renders what the stereo head sees of the rover's marker
// board on a textured ground, for a rover pose, PTU angles, a calibration and LED states.
// An honest camera: the LED is an 8 mm disc of given radiance imaged through the
// calibration's lens (distortion included), blurred by a Gaussian PSF and integrated over
// each pixel; the ground is lit by an ambient level that drifts slightly from frame to
// frame; every pixel gets read and shot noise and is quantized to 8 bits. Nothing here
// knows about the detector. docs/localization.md lists what the model leaves out.

#include "rosa/calib/calibration.h"
#include "rosa/capture/capture_set.h"
#include "rosa/frames/frames.h"
#include "rosa/scene/field.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

namespace rosa::scene {

// The rover on the ground (base frame). The marker board's LEDs lie on the rover's
// forward axis at ledOffsetMm(), ledHeightMm above the ground at the middle LED; a
// positive inclination raises the front.
struct RoverPose {
    double xMm = -2000;
    double yMm = 0;
    double headingDeg = 180;  // driving away from the lander
    double inclinationDeg = 0;
    double ledHeightMm = 250;
};

Eigen::Vector3d ledPositionBase(const RoverPose& pose, rosa::Led led);

struct Realism {
    double ledDiameterMm = 8.0;
    // Radiance of a lit LED at full brightness in grey levels per pixel it fills (the
    // camera's exposure folded in). A real LED is thousands of times brighter than the
    // ground; the marker board's brightness setting scales it down.
    double ledFullRadianceDn = 20000.0;
    double psfSigmaPx = 0.8;       // lens + sensor blur, Gaussian sigma
    double readNoiseDn = 1.0;      // sigma, grey levels
    double electronsPerDn = 20.0;  // shot noise: variance = level / electronsPerDn
    double ambientChange = 0.01;   // relative sigma of the scene's light between frames
    double groundMeanDn = 60.0;
    double groundContrast = 0.25;  // relative amplitude of the smooth ground texture
    double backgroundDn = 45.0;    // above the horizon (lobby walls)
    int supersample = 8;           // sub-pixels per pixel side for the LED spot
};

struct LedState {
    bool lit = false;
    double brightness = 1.0;  // 0..1 of full radiance
};
using LedStates = std::map<rosa::Led, LedState>;

// What the simulator knew about one LED in one camera.
struct LedTruth {
    bool visible = false;      // in front of the camera and inside the image
    Eigen::Vector3d cameraMm;  // in this camera's frame
    Eigen::Vector2d pixel;     // projection of the LED's centre, distorted
    double diameterPx = 0;     // apparent diameter of the disc
};

// How a capture set is taken beyond the thesis's one frame per state.
struct CaptureOptions {
    // Successive exposures of each state (the localizer averages them: noise / sqrt(n)).
    int exposures = 1;
    // 0: whole frames. Otherwise each lit frame keeps only the square around the LED's true
    // image reaching this many pixels beyond its spot (radius + 3 PSF sigma), and each
    // all-off frame the box around its camera's lit squares: compact recordings with the
    // very pixels of the whole frames. An LED outside the image keeps the whole frame.
    int cropMarginPx = 0;
};

class Renderer {
  public:
    Renderer(const calib::Calibration& calibration, Realism realism = {});
    // A field world's renderer (field.h): `calibration` is the cameras as built
    // (FieldWorld::cameras), `asBuilt` the head's and the rover's geometry and the sensors'
    // gain. Without it (the constructor above) the renderer is the nominal model, exactly.
    Renderer(const calib::Calibration& calibration, Realism realism, AsBuilt asBuilt);

    // One 8-bit grey frame. `noiseSeed` draws the sensor noise and the frame's ambient
    // light; the same seed gives the same frame.
    cv::Mat render(capture::Camera camera, const frames::PtuAngles& angles, const RoverPose& pose,
                   const LedStates& leds, uint64_t noiseSeed) const;

    LedTruth truth(capture::Camera camera, const frames::PtuAngles& angles, const RoverPose& pose,
                   rosa::Led led) const;

    // The marker-board brightness that makes the LED's spot peak `peakDn` grey levels over
    // the ground at this range (as an operator sets it to avoid clipping), capped at 1.
    double brightnessForPeak(double rangeMm, double peakDn) const;

    // A capture set as the thesis takes it: both cameras with every LED off, then each LED
    // of `leds` lit alone (`options.exposures` frames of each state). The manifest's truth
    // holds the pose, the LEDs' true positions, the realism, the options and the seed.
    capture::CaptureSet renderCaptureSet(const frames::PtuAngles& angles, const RoverPose& pose,
                                         const std::vector<rosa::Led>& leds, double brightness,
                                         uint64_t seed, const CaptureOptions& options = {}) const;

    // Where the LED really is, base frame (as built: off the nominal layout in a field world).
    Eigen::Vector3d ledBase(const RoverPose& pose, rosa::Led led) const;

    const Realism& realism() const { return realism_; }
    const std::optional<AsBuilt>& asBuilt() const { return asBuilt_; }
    const calib::Calibration& calibration() const { return calibration_; }
    // Camera (left or right) to base transform at the given PTU angles.
    Eigen::Isometry3d cameraToBase(capture::Camera camera, const frames::PtuAngles& angles) const;

  private:
    cv::Mat renderGround(capture::Camera camera, const frames::PtuAngles& angles) const;
    // render() over a ground radiance computed once for several frames.
    cv::Mat renderOver(const cv::Mat& ground, capture::Camera camera,
                       const frames::PtuAngles& angles, const RoverPose& pose,
                       const LedStates& leds, uint64_t noiseSeed) const;
    void addLed(cv::Mat& radiance, const LedTruth& t, double radianceDn) const;

    calib::Calibration calibration_;
    Realism realism_;
    std::optional<AsBuilt> asBuilt_;
    frames::LanderFrames frames_;
    // Undistorted normalized ray (x, y) of every pixel, per camera (CV_64FC2).
    cv::Mat rays_[2];
    // The last ground radiance rendered per camera, for the angles it was rendered at
    // (read-only once made: frames share it).
    struct GroundCache {
        struct Entry {
            frames::PtuAngles angles;
            cv::Mat ground;
        };
        std::mutex mutex;
        Entry entries[2];
        GroundCache() = default;
        // A copy of a renderer starts with an empty cache of its own.
        GroundCache(const GroundCache&) {}
        GroundCache& operator=(const GroundCache&) { return *this; }
    };
    mutable GroundCache groundCache_;
};

// PTU angles that put `targetBase` on `pixel` of the left image, as the tracker leaves
// them once it has converged (Newton iteration on the frame chain and the lens model).
frames::PtuAngles aimAt(const calib::Calibration& calibration, const Eigen::Vector3d& targetBase,
                        const Eigen::Vector2d& pixel = {320, 240});

nlohmann::json toJson(const Realism& realism);

}  // namespace rosa::scene
