#pragma once
// How old a value is against how often it should arrive: a window shows a value as live
// only while it is fresh, and greys it with its age once it is stale (docs/operator/).
// The clock is injected, so tests age a value by advancing a ManualClock.

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "rosa/core/clock.h"

namespace rosa {

class Freshness {
  public:
    // `period`: how often the value should arrive. It is stale once it is older than the
    // period plus a grace (half a period, at least 300 ms) that absorbs scheduling jitter,
    // so a 100 ms status goes stale after 400 ms and a 1 s one after 1.5 s.
    Freshness(const Clock& clock, Duration period)
        : clock_(&clock),
          period_(period),
          limit_(period + std::max<Duration>(period / 2, std::chrono::milliseconds(300))) {}

    // The value arrived now.
    void touch() { last_ = clock_->now(); }
    // Forget it (disconnected): neither fresh nor stale, just unknown.
    void reset() { last_.reset(); }

    bool known() const { return last_.has_value(); }
    // Age of the value; empty before the first one.
    std::optional<Duration> age() const {
        if (!last_)
            return std::nullopt;
        return std::max(Duration::zero(), clock_->now() - *last_);
    }
    // A value arrived and is older than the limit.
    bool stale() const { return last_ && clock_->now() - *last_ > limit_; }
    bool fresh() const { return last_ && !stale(); }
    Duration period() const { return period_; }
    Duration limit() const { return limit_; }
    const Clock& clock() const { return *clock_; }

  private:
    const Clock* clock_;
    Duration period_;
    Duration limit_;
    std::optional<TimePoint> last_;
};

// An age as an operator reads it: "0.6 s", "12 s", "3 min".
inline std::string formatAge(Duration age) {
    const double s = toSeconds(age);
    char text[32];
    if (s < 10)
        std::snprintf(text, sizeof text, "%.1f s", s);
    else if (s < 120)
        std::snprintf(text, sizeof text, "%.0f s", s);
    else
        std::snprintf(text, sizeof text, "%.0f min", s / 60);
    return text;
}

}  // namespace rosa
