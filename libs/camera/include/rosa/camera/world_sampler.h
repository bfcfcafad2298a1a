#pragma once
// The simulated world as the cameras see it over time. A camera integrates light over its
// exposure and delivers the frame later, so what a frame shows is the world as it was, not
// as it is when the frame is read: the sampler records the world (rover pose, LEDs, PTU
// angles) at a fixed rate on its own thread and answers "what did it look like between t0
// and t1". Ground truth: only the simulated cameras and evaluation programs read it.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "rosa/core/clock.h"
#include "rosa/frames/frames.h"
#include "rosa/scene/renderer.h"

namespace rosa::camera {

struct WorldState {
    TimePoint time{};
    scene::RoverPose rover;  // where the rover really is
    bool roverPresent = false;
    scene::LedStates leds;  // what the board really lights
    frames::PtuAngles ptu;  // the angles the PTU has really reached
    // From over(): the PTU's angles at the start and the end of the interval (a moving
    // head smears a field camera's exposure). Elsewhere equal to `ptu`.
    frames::PtuAngles ptuStart, ptuEnd;
};

// Reads the world now (from the simulators: rosad's SimulatedRover, the PTU simulator).
using WorldProbe = std::function<WorldState()>;

class WorldSampler {
  public:
    // Samples every `period` of `clock` time, keeping `history` of it.
    WorldSampler(WorldProbe probe, Clock& clock, Duration period = std::chrono::milliseconds(10),
                 Duration history = std::chrono::seconds(4));
    ~WorldSampler();
    WorldSampler(const WorldSampler&) = delete;
    WorldSampler& operator=(const WorldSampler&) = delete;

    // The world over [t0, t1]: rover and PTU at the middle of the interval, each LED's light
    // averaged over it (an LED switched mid-exposure shows at part of its brightness).
    // Waits until samples up to t1 exist. Empty if the interval is older than the history.
    std::optional<WorldState> over(TimePoint t0, TimePoint t1);
    // The newest sample.
    WorldState latest();
    Clock& clock() { return clock_; }

  private:
    void run();
    WorldState sampleAt(TimePoint t) const;  // under mutex_

    WorldProbe probe_;
    Clock& clock_;
    Duration period_;
    Duration history_;
    std::mutex mutex_;
    std::condition_variable sampled_;
    std::deque<WorldState> samples_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

}  // namespace rosa::camera
