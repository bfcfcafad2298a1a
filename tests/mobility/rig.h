#pragma once
// A simulated rover on a ManualClock: the engine ticks every 20 ms of simulated time.

#include <functional>
#include <optional>
#include <vector>

#include "rosa/core/clock.h"
#include "rosa/mobility/engine.h"
#include "rosa/mobility/simulated_track_drive.h"

namespace rosa::mobility::testing {

// The drive commands the tests send most.
inline DriveCommand straight(double v) {
    DriveCommand c;
    c.mode = DriveMode::Straight;
    c.speed_mm_s = v;
    return c;
}

inline DriveCommand straightDistance(double v, double d) {
    DriveCommand c;
    c.mode = DriveMode::StraightDistance;
    c.speed_mm_s = v;
    c.distance_mm = d;
    return c;
}

struct Rig {
    explicit Rig(SimulationConfig sim = quietSimulation(), EngineConfig engineConfig = {})
        : drive(clock, sim), engine(drive, clock, engineConfig) {
        engine.activate();
    }

    static SimulationConfig quietSimulation() {
        SimulationConfig s;
        s.speed_noise = 0.0;
        return s;
    }

    // Runs for `seconds` of simulated time or until `until` is true; keep-alives flow unless
    // `keepAlive` is false. Returns the events seen.
    std::vector<MotionEvent> run(double seconds, bool keepAlive = true,
                                 const std::function<void()>& eachTick = {}) {
        std::vector<MotionEvent> seen;
        for (double t = 0; t < seconds; t += 0.02) {
            clock.advance(std::chrono::milliseconds(20));
            if (keepAlive)
                engine.keepAlive();
            if (eachTick)
                eachTick();
            auto events = engine.tick();
            seen.insert(seen.end(), events.begin(), events.end());
        }
        return seen;
    }

    // Runs until the command with `id` ends and the rover is idle again (or the time is up).
    std::optional<MotionEvent> runToEnd(std::uint64_t id, double maxSeconds = 300,
                                        const std::function<void()>& eachTick = {}) {
        std::optional<MotionEvent> end;
        for (double t = 0; t < maxSeconds; t += 0.02) {
            for (const auto& e : run(0.02, true, eachTick))
                if (e.command_id == id)
                    end = e;
            if (end && engine.status().state == Engine::State::Idle)
                break;
        }
        return end;
    }

    ManualClock clock;
    SimulatedTrackDrive drive;
    Engine engine;
};

}  // namespace rosa::mobility::testing
