#pragma once
// Tracked-vehicle kinematics with the CG off the track midline, and track slip.
//
// In the rover frame (+Y forward, +X right, CG at the origin) the left track runs at
// x = -dL and the right one at x = +dR (dL + dR = baseline B). A rigid body moving with
// forward speed v and heading rate w (CCW positive) gives
//     vL = v - w*dL,   vR = v + w*dR          (ground speeds of the tracks)
// and back
//     w = (vR - vL) / B,   v = (vL*dR + vR*dL) / B.
// A turn of radius R (centre at (R, 0): right of the rover for R > 0) at heading rate w
// moves the CG at v = -w*R: R > 0 with w < 0 (clockwise) drives forward turning right,
// R < 0 with w > 0 drives forward turning left, and the other two sign pairs drive the
// same circles backward.
//
// Slip s (0 <= s < 1) is the fraction of belt motion lost on the ground:
// ground = belt * (1 - s). Commands are ground speeds; the drives are sent belt speeds.

#include "rosa/mobility_protocol/parameters.h"
#include "rosa/mobility_protocol/types.h"

namespace rosa::mobility {

class Kinematics {
  public:
    explicit Kinematics(const MobilityParameters& parameters);

    TrackSpeeds tracksFor(BodyVelocity body) const;
    BodyVelocity bodyFor(TrackSpeeds ground) const;
    // The circle of radius R (signed, mm) at heading rate omega (rad/s, CCW positive).
    TrackSpeeds tracksForTurn(double radius_mm, double omega_rad_s) const;

    TrackSpeeds beltForGround(TrackSpeeds ground) const;
    TrackSpeeds groundForBelt(TrackSpeeds belt) const;

    // True when |radius| is so large that its curvature is below the infinite-radius
    // tolerance: the motion is a straight line.
    bool isStraight(double radius_mm) const;
    bool isZeroAngle(double angle_rad) const;

    const MobilityParameters& parameters() const { return parameters_; }

  private:
    MobilityParameters parameters_;
};

// Moves `pose` by a forward distance ds (mm) and a heading change dtheta (rad), the
// motion being a circular arc (exact for constant track speeds over the step).
Pose integrateArc(Pose pose, double ds_mm, double dtheta_rad);

}  // namespace rosa::mobility
