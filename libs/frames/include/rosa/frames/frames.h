#pragma once
// The lander's frame chain (thesis section 4.3, errata resolved; docs/localization.md):
// left camera (at the current PTU angles) -> moved PTU frame -> PTU initial frame -> base
// frame on the ground at the foot of the mast. Base axes: Z up, X such that the cameras
// at pan 0 look along -X ("ahead of the lander" is negative X).

#include "rosa/calib/calibration.h"

#include <Eigen/Geometry>

namespace rosa::frames {

struct PtuAngles {
    double panDeg = 0;
    double tiltDeg = 0;
};

// P_init = Rz(pan) * Ry(tilt) * P_moved (eq. 4.16-4.19: pan first, then tilt about the
// moved tilt axis).
Eigen::Matrix3d ptuRotation(double panDeg, double tiltDeg);

class LanderFrames {
  public:
    explicit LanderFrames(const calib::LanderChain& chain);

    // Maps points in the left camera frame at `angles` to the base frame.
    Eigen::Isometry3d leftCameraToBase(const PtuAngles& angles) const;
    Eigen::Isometry3d baseToLeftCamera(const PtuAngles& angles) const;
    // The fixed mount: PTU (moved) frame -> left camera frame, P_c = R1 (P_p + T2) + T1.
    const Eigen::Isometry3d& ptuToLeftCamera() const { return ptuToCamera_; }
    // PTU initial frame -> base frame: P_b = P_p - T3.
    Eigen::Isometry3d ptuToBase() const;

    Eigen::Vector3d leftCameraCentreInPtu() const;
    Eigen::Vector3d rotationCentreInBase() const;

  private:
    calib::LanderChain chain_;
    Eigen::Isometry3d ptuToCamera_;
};

// Heading and inclination of the rover from two LEDs in the base frame (Figures 64, 65):
// heading is the angle of the rear->front vector's ground projection from +X,
// counter-clockwise positive, in (-180, 180]; inclination its angle above the ground.
struct Attitude {
    double headingDeg = 0;
    double inclinationDeg = 0;
};
Attitude attitudeFromLeds(const Eigen::Vector3d& rearBase, const Eigen::Vector3d& frontBase);

// Angle of view (eq. 5.7): alpha = 2 atan(d / 2f), d and f in pixels.
struct FieldOfView {
    double horizontalDeg = 0;
    double verticalDeg = 0;
};
FieldOfView fieldOfView(const calib::CameraModel& camera);

double degToRad(double deg);
double radToDeg(double rad);

}  // namespace rosa::frames
