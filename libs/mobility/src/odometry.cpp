#include "rosa/mobility/odometry.h"

#include <numeric>
#include <stdexcept>

namespace rosa::mobility {

Odometry::Odometry(const MobilityParameters& parameters, double counts_per_mm, Pose start)
    : kinematics_(parameters), counts_per_mm_(counts_per_mm), pose_(start) {
    if (!(counts_per_mm > 0.0))
        throw std::invalid_argument("encoder counts per mm must be positive");
}

void Odometry::update(const EncoderReading& reading) {
    if (!last_) {
        last_ = reading;
        return;
    }
    const double dt = toSeconds(reading.time - last_->time);
    const TrackSpeeds beltTravel{
        static_cast<double>(reading.left_counts - last_->left_counts) / counts_per_mm_,
        static_cast<double>(reading.right_counts - last_->right_counts) / counts_per_mm_};
    const TrackSpeeds ground = kinematics_.groundForBelt(beltTravel);
    const BodyVelocity step = kinematics_.bodyFor(ground);  // mm and rad over this step
    pose_ = integrateArc(pose_, step.forward_mm_s, step.omega_rad_s);
    distance_mm_ += std::abs(step.forward_mm_s);
    turned_rad_ += step.omega_rad_s;
    if (dt > 0.0)
        speeds_ = {ground.left_mm_s / dt, ground.right_mm_s / dt};
    last_ = reading;
}

void Odometry::reset(Pose pose) {
    pose_ = pose;
    distance_mm_ = 0.0;
    turned_rad_ = 0.0;
}

void Odometry::setParameters(const MobilityParameters& parameters) {
    kinematics_ = Kinematics(parameters);
}

SpeedAverage::SpeedAverage(int samples) {
    setSamples(samples);
}

void SpeedAverage::add(double value) {
    values_.push_back(value);
    while (values_.size() > samples_)
        values_.pop_front();
}

double SpeedAverage::value() const {
    if (values_.empty())
        return 0.0;
    return std::accumulate(values_.begin(), values_.end(), 0.0) /
           static_cast<double>(values_.size());
}

void SpeedAverage::setSamples(int samples) {
    if (samples < 1)
        throw std::invalid_argument("the number of speed samples must be at least 1");
    samples_ = static_cast<std::size_t>(samples);
    while (values_.size() > samples_)
        values_.pop_front();
}

}  // namespace rosa::mobility
