#pragma once
// Time, injected: drivers, simulators and services take a Clock so that tests run on a
// ManualClock and never sleep to wait for something, and simulations can run faster.

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace rosa {

using Duration = std::chrono::nanoseconds;
using TimePoint = std::chrono::time_point<std::chrono::steady_clock, Duration>;

class Clock {
  public:
    virtual ~Clock() = default;
    virtual TimePoint now() const = 0;
    // Blocks the caller until `d` of this clock's time has passed.
    virtual void sleepFor(Duration d) = 0;
};

// The machine's monotonic clock.
class SteadyClock final : public Clock {
  public:
    TimePoint now() const override;
    void sleepFor(Duration d) override;
    static SteadyClock& instance();
};

// Real time multiplied by `scale` (2.0 runs twice as fast): for simulators whose motion
// should be watched in real time or run faster in tests.
class ScaledClock final : public Clock {
  public:
    explicit ScaledClock(double scale);
    TimePoint now() const override;
    void sleepFor(Duration d) override;
    double scale() const { return scale_; }

  private:
    double scale_;
    std::chrono::steady_clock::time_point origin_;
};

// Time that moves only when told. sleepFor() advances it (single-threaded tests);
// advance() wakes threads blocked in waitUntil().
class ManualClock final : public Clock {
  public:
    explicit ManualClock(TimePoint start = TimePoint{});
    TimePoint now() const override;
    void sleepFor(Duration d) override;
    void advance(Duration d);
    // Blocks until now() >= t (some other thread must advance()).
    void waitUntil(TimePoint t);

  private:
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    TimePoint now_;
};

inline double toSeconds(Duration d) {
    return std::chrono::duration<double>(d).count();
}
inline Duration fromSeconds(double s) {
    return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}

}  // namespace rosa
