#include "rosa/frames/frames.h"

#include <cmath>

namespace rosa::frames {

double degToRad(double deg) {
    return deg * M_PI / 180.0;
}
double radToDeg(double rad) {
    return rad * 180.0 / M_PI;
}

Eigen::Matrix3d ptuRotation(double panDeg, double tiltDeg) {
    // Eigen's AngleAxis about Z and Y gives exactly eq. 4.16 and 4.18.
    return (Eigen::AngleAxisd(degToRad(panDeg), Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(degToRad(tiltDeg), Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
}

LanderFrames::LanderFrames(const calib::LanderChain& chain) : chain_(chain) {
    ptuToCamera_.setIdentity();
    ptuToCamera_.linear() = chain_.R1;
    ptuToCamera_.translation() = chain_.R1 * chain_.T2 + chain_.T1;
}

Eigen::Isometry3d LanderFrames::ptuToBase() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = -chain_.T3;
    return t;
}

Eigen::Isometry3d LanderFrames::leftCameraToBase(const PtuAngles& angles) const {
    Eigen::Isometry3d rotation = Eigen::Isometry3d::Identity();
    rotation.linear() = ptuRotation(chain_.panSign * angles.panDeg, angles.tiltDeg);
    // Eq. 4.28 with erratum 1: the inverse of the mount, not its transpose.
    return ptuToBase() * rotation * ptuToCamera_.inverse();
}

Eigen::Isometry3d LanderFrames::baseToLeftCamera(const PtuAngles& angles) const {
    return leftCameraToBase(angles).inverse();
}

Eigen::Vector3d LanderFrames::leftCameraCentreInPtu() const {
    return ptuToCamera_.inverse().translation();
}

Eigen::Vector3d LanderFrames::rotationCentreInBase() const {
    return ptuToBase().translation();
}

Attitude attitudeFromLeds(const Eigen::Vector3d& rearBase, const Eigen::Vector3d& frontBase) {
    const Eigen::Vector3d v = frontBase - rearBase;
    Attitude a;
    a.headingDeg = radToDeg(std::atan2(v.y(), v.x()));
    if (a.headingDeg <= -180.0) {
        a.headingDeg += 360.0;
    }
    a.inclinationDeg = radToDeg(std::atan2(v.z(), std::hypot(v.x(), v.y())));
    return a;
}

FieldOfView fieldOfView(const calib::CameraModel& camera) {
    return {radToDeg(2 * std::atan(camera.imageSize.width / (2 * camera.fx))),
            radToDeg(2 * std::atan(camera.imageSize.height / (2 * camera.fy)))};
}

}  // namespace rosa::frames
