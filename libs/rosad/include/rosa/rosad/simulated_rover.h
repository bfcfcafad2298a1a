#pragma once
// The simulated rover as one world, shared by rosad's modules under --sim: the mobility
// module's simulated tracks tell where the rover really is, the marker module's board
// simulator tells which LEDs really shine, and whoever renders a view of the rover (the
// rover's own camera, `rosa sim`'s lander cameras) reads both here. This is ground truth:
// it never travels over the hub, so no ground program (the tracker above all) can see it.

#include <array>
#include <functional>
#include <mutex>
#include <optional>

namespace rosa::rosad {

// A pose on the ground in the site frame: the lander's base frame (docs/site-frame.md),
// origin at the foot of the lander's mast, X and Y on the ground, heading counter-
// clockwise from +X.
struct SitePose {
    double xMm = 0;
    double yMm = 0;
    double headingDeg = 0;
};

// One LED as the board drives it: on or off, and its brightness 0..255.
struct SimulatedLed {
    bool on = false;
    int brightness = 0;
    double lightFraction() const { return on ? brightness / 255.0 : 0.0; }
};
// Rear, middle, front (rosa::Led order).
using SimulatedLeds = std::array<SimulatedLed, 3>;

// Thread-safe: the sources are called on whichever thread reads.
class SimulatedRover {
  public:
    using PoseSource = std::function<SitePose()>;
    using LedSource = std::function<SimulatedLeds()>;

    void setPoseSource(PoseSource source) {
        std::lock_guard<std::mutex> lock(mutex_);
        pose_ = std::move(source);
    }
    void setLedSource(LedSource source) {
        std::lock_guard<std::mutex> lock(mutex_);
        leds_ = std::move(source);
    }
    // Empty until the mobility module has started its simulated tracks.
    std::optional<SitePose> truePose() const {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!pose_)
            return std::nullopt;
        return pose_();
    }
    // All off until the marker module has started its board simulator.
    SimulatedLeds leds() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return leds_ ? leds_() : SimulatedLeds{};
    }

  private:
    mutable std::mutex mutex_;
    PoseSource pose_;
    LedSource leds_;
};

}  // namespace rosa::rosad
