#include "rosa/core/clock.h"

#include <thread>

namespace rosa {

TimePoint SteadyClock::now() const {
    return std::chrono::time_point_cast<Duration>(std::chrono::steady_clock::now());
}

void SteadyClock::sleepFor(Duration d) {
    std::this_thread::sleep_for(d);
}

SteadyClock& SteadyClock::instance() {
    static SteadyClock clock;
    return clock;
}

ScaledClock::ScaledClock(double scale) : scale_(scale), origin_(std::chrono::steady_clock::now()) {}

TimePoint ScaledClock::now() const {
    const auto real = std::chrono::steady_clock::now() - origin_;
    return TimePoint{fromSeconds(toSeconds(real) * scale_)};
}

void ScaledClock::sleepFor(Duration d) {
    std::this_thread::sleep_for(fromSeconds(toSeconds(d) / scale_));
}

ManualClock::ManualClock(TimePoint start) : now_(start) {}

TimePoint ManualClock::now() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return now_;
}

void ManualClock::sleepFor(Duration d) {
    advance(d);
}

void ManualClock::advance(Duration d) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        now_ += d;
    }
    changed_.notify_all();
}

void ManualClock::waitUntil(TimePoint t) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return now_ >= t; });
}

}  // namespace rosa
