#include "rosa/mobility/simulated_track_drive.h"

#include <algorithm>
#include <cmath>

namespace rosa::mobility {
namespace {

constexpr Duration kStep = std::chrono::milliseconds(2);

double approach(double current, double target, double maxChange) {
    if (target > current)
        return std::min(target, current + maxChange);
    return std::max(target, current - maxChange);
}

}  // namespace

SimulatedTrackDrive::SimulatedTrackDrive(Clock& clock, SimulationConfig config)
    : clock_(clock),
      config_(config),
      truth_(config.truth),
      simulated_(clock.now()),
      lastCommand_(clock.now()),
      pose_(config.start),
      random_(config.seed) {}

void SimulatedTrackDrive::advanceTo(TimePoint now) {
    while (simulated_ + kStep <= now) {
        const double dt = toSeconds(kStep);
        TrackSpeeds target = commanded_;
        if (!fault_.empty() || simulated_ - lastCommand_ > kCommandTimeout)
            target = {};
        const double dv = config_.motor_acceleration_mm_s2 * dt;
        belt_.left_mm_s = approach(belt_.left_mm_s, target.left_mm_s, dv);
        belt_.right_mm_s = approach(belt_.right_mm_s, target.right_mm_s, dv);
        leftBelt_mm_ += belt_.left_mm_s * dt;
        rightBelt_mm_ += belt_.right_mm_s * dt;
        TrackSpeeds ground = truth_.groundForBelt(belt_);
        ground.left_mm_s *= 1.0 + config_.speed_noise * noise_(random_);
        ground.right_mm_s *= 1.0 + config_.speed_noise * noise_(random_);
        const BodyVelocity body = truth_.bodyFor(ground);
        pose_ = integrateArc(pose_, body.forward_mm_s * dt, body.omega_rad_s * dt);
        simulated_ += kStep;
    }
}

void SimulatedTrackDrive::setBeltSpeeds(TrackSpeeds belt) {
    std::lock_guard<std::mutex> lock(mutex_);
    advanceTo(clock_.now());
    const double limit = config_.max_belt_speed_mm_s;
    commanded_ = {std::clamp(belt.left_mm_s, -limit, limit),
                  std::clamp(belt.right_mm_s, -limit, limit)};
    lastCommand_ = clock_.now();
}

void SimulatedTrackDrive::stop() {
    setBeltSpeeds({});
}

EncoderReading SimulatedTrackDrive::readEncoders() {
    std::lock_guard<std::mutex> lock(mutex_);
    advanceTo(clock_.now());
    return {static_cast<std::int64_t>(std::floor(leftBelt_mm_ * config_.counts_per_mm)),
            static_cast<std::int64_t>(std::floor(rightBelt_mm_ * config_.counts_per_mm)),
            simulated_};
}

std::string SimulatedTrackDrive::fault() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return fault_;
}

TrackDriveInfo SimulatedTrackDrive::info() const {
    return {config_.counts_per_mm, config_.max_belt_speed_mm_s, "simulated tracks"};
}

Pose SimulatedTrackDrive::truePose() {
    std::lock_guard<std::mutex> lock(mutex_);
    advanceTo(clock_.now());
    return pose_;
}

TrackSpeeds SimulatedTrackDrive::beltSpeeds() {
    std::lock_guard<std::mutex> lock(mutex_);
    advanceTo(clock_.now());
    return belt_;
}

void SimulatedTrackDrive::injectFault(const std::string& fault) {
    std::lock_guard<std::mutex> lock(mutex_);
    advanceTo(clock_.now());
    fault_ = fault;
}

}  // namespace rosa::mobility
