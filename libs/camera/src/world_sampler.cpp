#include "rosa/camera/world_sampler.h"

#include <algorithm>

namespace rosa::camera {

WorldSampler::WorldSampler(WorldProbe probe, Clock& clock, Duration period, Duration history)
    : probe_(std::move(probe)), clock_(clock), period_(period), history_(history) {
    {
        WorldState first = probe_();
        first.time = clock_.now();
        first.ptuStart = first.ptuEnd = first.ptu;
        samples_.push_back(first);
    }
    thread_ = std::thread([this] { run(); });
}

WorldSampler::~WorldSampler() {
    stop_ = true;
    thread_.join();
}

void WorldSampler::run() {
    while (!stop_) {
        clock_.sleepFor(period_);
        WorldState state = probe_();
        state.time = clock_.now();
        state.ptuStart = state.ptuEnd = state.ptu;
        std::lock_guard<std::mutex> lock(mutex_);
        samples_.push_back(std::move(state));
        while (samples_.size() > 2 && samples_.back().time - samples_.front().time > history_) {
            samples_.pop_front();
        }
        sampled_.notify_all();
    }
}

WorldState WorldSampler::latest() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.back();
}

WorldState WorldSampler::sampleAt(TimePoint t) const {
    auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                               [](const WorldState& s, TimePoint v) { return s.time < v; });
    if (it == samples_.end())
        return samples_.back();
    return *it;
}

std::optional<WorldState> WorldSampler::over(TimePoint t0, TimePoint t1) {
    std::unique_lock<std::mutex> lock(mutex_);
    // The sampler runs on the same clock: in real or scaled time this is at most a period.
    sampled_.wait_for(lock, std::chrono::seconds(2),
                      [&] { return stop_ || samples_.back().time >= t1; });
    if (samples_.front().time > t0 + period_)
        return std::nullopt;
    WorldState out = sampleAt(t0 + (t1 - t0) / 2);
    out.ptuStart = sampleAt(t0).ptu;
    out.ptuEnd = sampleAt(t1).ptu;
    // Each LED's light, averaged over the samples inside the exposure.
    std::map<rosa::Led, double> light;
    int count = 0;
    for (const WorldState& s : samples_) {
        if (s.time < t0 || s.time > t1)
            continue;
        ++count;
        for (const auto& [led, state] : s.leds) {
            light[led] += state.lit ? state.brightness : 0.0;
        }
    }
    if (count > 0) {
        for (auto& [led, state] : out.leds) {
            const double mean = light[led] / count;
            state.lit = mean > 0;
            state.brightness = mean;
        }
    }
    return out;
}

}  // namespace rosa::camera
