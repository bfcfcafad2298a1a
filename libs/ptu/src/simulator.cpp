#include "rosa/ptu/simulator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>
#include <utility>

#include "rosa/ptu/protocol.h"
#include "rosa/serial/fault_stream.h"
#include "rosa/serial/pty.h"

namespace rosa::ptu {

Model parseModel(const std::string& text) {
    if (text == "46-70")
        return Model::Ptu46_70;
    if (text == "46-17.5")
        return Model::Ptu46_17_5;
    throw std::invalid_argument("unknown PTU model '" + text + "' (known: 46-70, 46-17.5)");
}

std::string modelName(Model model) {
    return model == Model::Ptu46_70 ? "46-70" : "46-17.5";
}

UnitGeometry geometryFor(Model model) {
    if (model == Model::Ptu46_70) {
        // 46.2857" per position: -160..160 deg pan, -45..30 deg tilt at the stops.
        return {46.2857, -12445, 12445, -3500, 2334};
    }
    return {185.1428, -3100, 3100, -910, 607};
}

namespace {

constexpr double kStep = 0.001;  // integration step, seconds of clock time

struct Axis1 {
    double position = 0;  // positions
    double velocity = 0;  // positions/s, signed
    long target = 0;
    std::optional<long> pending;  // slaved mode: stored, started by A
    long speed = 1000, acceleration = 2000, base = 1000, upper = 2902, lower = 31;
    long minLimit = 0, maxLimit = 0;  // measured at reset
    long stopMin = 0, stopMax = 0;    // the hardware
    struct Saved {
        long speed, acceleration, base, upper, lower;
    } saved{1000, 2000, 1000, 2902, 31};

    // Pure velocity mode (CV): the axis runs at `velocityCommand` (signed) within `low`..`high`.
    bool velocityMode = false;
    long velocityCommand = 0;
    double low = 0, high = 0;  // where a velocity-mode axis stops: soft limits or the stops

    bool moving() const {
        if (velocityMode)
            return velocity != 0 || (velocityCommand != 0 && !blocked());
        return velocity != 0 || std::lround(position) != target;
    }
    // Velocity mode: at a bound and commanded further out.
    bool blocked() const {
        return (velocityCommand > 0 && position >= high) ||
               (velocityCommand < 0 && position <= low);
    }

    // One step of velocity mode: towards the commanded speed at PA (the speed changes on the
    // fly); the axis stops dead at its bound. Returns true when it ran into the bound.
    bool stepVelocity(double dt) {
        const double wanted = blocked() ? 0.0 : static_cast<double>(velocityCommand);
        const double a = std::max<double>(static_cast<double>(acceleration), 1);
        if (velocity < wanted)
            velocity = std::min(wanted, velocity + a * dt);
        else if (velocity > wanted)
            velocity = std::max(wanted, velocity - a * dt);
        position += velocity * dt;
        target = rounded();
        if (position >= high || position <= low) {
            const bool wasMoving = velocity != 0;
            position = std::clamp(position, low, high);
            velocity = 0;
            target = rounded();
            return wasMoving;
        }
        return false;
    }
    long rounded() const { return std::lround(position); }

    // One integration step of the symmetric trapezoid that starts at the base speed.
    // Returns true if the axis ran into a hardware stop.
    bool step(double dt) {
        const double toGo = static_cast<double>(target) - position;
        if (std::fabs(toGo) < 0.5 && std::fabs(velocity) <= std::max<double>(base, 1)) {
            position = static_cast<double>(target);
            velocity = 0;
            return false;
        }
        const double dir = toGo > 0 ? 1.0 : -1.0;
        double v = velocity * dir;  // speed towards the target (negative: moving away)
        const double cruise = static_cast<double>(speed);
        const double start = std::min(static_cast<double>(base), cruise);
        const double a = std::max<double>(static_cast<double>(acceleration), 1);
        const double stopping = v > start ? (v * v - start * start) / (2 * a) : 0.0;
        if (v < 0) {
            v += a * dt;  // turn round
        } else if (std::fabs(toGo) <= stopping) {
            v = std::max(start, v - a * dt);
        } else if (v < start) {
            v = start;
        } else {
            v = std::min(cruise, v + a * dt);
            if (v > cruise)
                v = cruise;
        }
        double next = position + dir * v * dt;
        if ((dir > 0 && next >= static_cast<double>(target)) ||
            (dir < 0 && next <= static_cast<double>(target))) {
            next = static_cast<double>(target);
            v = 0;
        }
        position = next;
        velocity = dir * v;
        if (position > static_cast<double>(stopMax) || position < static_cast<double>(stopMin)) {
            position = position > static_cast<double>(stopMax) ? static_cast<double>(stopMax)
                                                               : static_cast<double>(stopMin);
            velocity = 0;
            target = rounded();
            return true;
        }
        return false;
    }

    // Where the axis comes to rest if it decelerates now.
    long stoppingPoint() const {
        const double v = std::fabs(velocity);
        const double start =
            std::min<double>(static_cast<double>(base), static_cast<double>(speed));
        const double d =
            v > start ? (v * v - start * start) / (2 * static_cast<double>(acceleration)) : 0.0;
        return std::lround(position + (velocity >= 0 ? d : -d));
    }
};

}  // namespace

struct Simulator::Impl {
    SimulatorConfig config;
    Clock& clock;
    UnitGeometry geometry;
    serial::PtyPair pty;
    serial::FaultStream wire;
    std::mt19937 rng;

    mutable std::mutex mutex;
    Axis1 pan, tilt;
    TimePoint lastUpdate;
    bool echo = true, verbose = true, limitsEnabled = true, slaved = false, resetting = false;
    bool velocityMode = false;  // CV (pure velocity) rather than CI (independent)
    long commandsServed = 0, resets = 0;
    std::function<void(const std::string&)> sink;

    std::atomic<bool> stopping{false};
    std::thread thread;

    Impl(SimulatorConfig c, Clock& clk, std::optional<std::filesystem::path> link)
        : config(std::move(c)),
          clock(clk),
          geometry(geometryFor(config.model)),
          pty(std::move(link)),
          wire(pty.master(), config.faults, clk),
          rng(config.seed) {
        for (Axis1* axis : {&pan, &tilt}) {
            axis->stopMin = axis == &pan ? geometry.panStopMin : geometry.tiltStopMin;
            axis->stopMax = axis == &pan ? geometry.panStopMax : geometry.tiltStopMax;
        }
        measureLimits();  // the power-up reset, already done when the host connects
        lastUpdate = clock.now();
    }

    void measureLimits() {
        std::uniform_int_distribution<long> margin(2, 8);
        for (Axis1* axis : {&pan, &tilt}) {
            axis->minLimit = axis->stopMin + margin(rng);
            axis->maxLimit = axis->stopMax - margin(rng);
        }
    }

    void emitEvent(const std::string& line) {
        if (sink)
            sink(line);
    }

    // Moves the model on to the clock's now; caller holds the mutex.
    void advance() {
        const TimePoint now = clock.now();
        double elapsed = toSeconds(now - lastUpdate);
        lastUpdate = now;
        if (resetting)
            return;  // the reset sequence moves the axes itself
        const bool wasMoving = pan.moving() || tilt.moving();
        for (Axis1* a : {&pan, &tilt}) {
            a->velocityMode = velocityMode;
            a->low = static_cast<double>(limitsEnabled ? a->minLimit : a->stopMin);
            a->high = static_cast<double>(limitsEnabled ? a->maxLimit : a->stopMax);
        }
        const auto step = [](Axis1& a, double dt) {
            return a.velocityMode ? a.stepVelocity(dt) : a.step(dt);
        };
        while (elapsed > 0 && (pan.moving() || tilt.moving())) {
            const double dt = std::min(kStep, elapsed);
            elapsed -= dt;
            if (pan.moving() && step(pan, dt))
                wire.writeImmediate("!P");
            if (tilt.moving() && step(tilt, dt))
                wire.writeImmediate("!T");
        }
        if (wasMoving && !pan.moving() && !tilt.moving()) {
            emitEvent("motion ended at pan " + std::to_string(pan.rounded()) + " tilt " +
                      std::to_string(tilt.rounded()) + " positions");
        }
    }

    void reply(const std::string& text) { wire.write(text + std::string(kLineEnd)); }

    std::string setTarget(Axis1& axis, ptu::Axis which, long target) {
        if (velocityMode)
            return std::string(kPositionInVelocityMode);
        if (limitsEnabled) {
            if (target > axis.maxLimit)
                return maxPositionError(which, axis.maxLimit);
            if (target < axis.minLimit)
                return minPositionError(which, axis.minLimit);
        }
        if (slaved) {
            axis.pending = target;
        } else {
            axis.target = target;
        }
        return "*";
    }

    std::string setSpeedValue(Axis1& axis, ptu::Axis which, long& field, long value, bool bounded) {
        if (bounded && value > axis.upper)
            return maxSpeedError(which, axis.upper);
        if (bounded && value < axis.lower)
            return minSpeedError(axis.lower);
        if (value < 0)
            return std::string(kIllegalArgument);
        field = value;
        return "*";
    }

    // PS/TS in pure velocity mode: a signed speed, its size within PL..PU (or 0: stop).
    std::string setVelocity(Axis1& axis, ptu::Axis which, long value) {
        const long size = value < 0 ? -value : value;
        if (size > axis.upper)
            return maxSpeedError(which, axis.upper);
        if (size != 0 && size < axis.lower)
            return minSpeedError(axis.lower);
        axis.velocityCommand = value;
        return "*";
    }

    // Serves one command token; returns the reply line (without CR LF), or "" when the
    // command wrote its own reply (A, R).
    std::string serve(const std::string& token, std::unique_lock<std::mutex>& lock) {
        ++commandsServed;
        const ParsedCommand cmd = parseCommand(token);
        if (cmd.spec == nullptr)
            return std::string(kIllegalCommand);
        if (cmd.illegalArgument)
            return std::string(kIllegalArgument);
        const auto which = cmd.spec->axis.value_or(ptu::Axis::Pan);
        Axis1& axis = which == ptu::Axis::Pan ? pan : tilt;
        const bool query = !cmd.value.has_value();
        const auto numeric = [&](long v) { return numericReply(cmd.spec->id, which, v, verbose); };
        switch (cmd.spec->id) {
            case CommandId::Position:
                return query ? numeric(axis.rounded()) : setTarget(axis, which, *cmd.value);
            case CommandId::Offset:
                return query ? numeric(axis.pending.value_or(axis.target))
                             : setTarget(axis, which, axis.rounded() + *cmd.value);
            case CommandId::Resolution:
                return resolutionReply(geometry.arcsecPerPosition, verbose);
            case CommandId::MinPosition:
                return numeric(axis.minLimit);
            case CommandId::MaxPosition:
                return numeric(axis.maxLimit);
            case CommandId::Speed:
                if (velocityMode)
                    return query ? numeric(axis.velocityCommand)
                                 : setVelocity(axis, which, *cmd.value);
                return query ? numeric(axis.speed)
                             : setSpeedValue(axis, which, axis.speed, *cmd.value, true);
            case CommandId::Acceleration:
                if (!query && *cmd.value <= 0)
                    return std::string(kIllegalArgument);
                return query ? numeric(axis.acceleration)
                             : setSpeedValue(axis, which, axis.acceleration, *cmd.value, false);
            case CommandId::BaseSpeed:
                return query ? numeric(axis.base)
                             : setSpeedValue(axis, which, axis.base, *cmd.value, true);
            case CommandId::UpperSpeed:
                return query ? numeric(axis.upper)
                             : setSpeedValue(axis, which, axis.upper, *cmd.value, false);
            case CommandId::LowerSpeed:
                return query ? numeric(axis.lower)
                             : setSpeedValue(axis, which, axis.lower, *cmd.value, false);
            case CommandId::Halt:
                for (Axis1* a : {&pan, &tilt}) {
                    if (cmd.spec->axis && a != &axis)
                        continue;
                    a->target = a->stoppingPoint();
                    a->pending.reset();
                    a->velocityCommand = 0;
                }
                return "*";
            case CommandId::Limits:
                return limitsReply(limitsEnabled);
            case CommandId::LimitsEnable:
                limitsEnabled = true;
                return "*";
            case CommandId::LimitsDisable:
                limitsEnabled = false;
                return "*";
            case CommandId::Immediate:
                slaved = false;
                return "*";
            case CommandId::Slaved:
                slaved = true;
                return "*";
            case CommandId::SpeedMode:
                return speedModeReply(velocityMode);
            case CommandId::SpeedIndependent:
                if (velocityMode) {
                    // Back to positions: each axis decelerates to its stopping point.
                    velocityMode = false;
                    for (Axis1* a : {&pan, &tilt}) {
                        a->velocityCommand = 0;
                        a->velocityMode = false;
                        a->target = std::clamp(a->stoppingPoint(), a->stopMin, a->stopMax);
                    }
                }
                return "*";
            case CommandId::SpeedVelocity:
                if (!velocityMode) {
                    velocityMode = true;
                    for (Axis1* a : {&pan, &tilt}) {
                        a->pending.reset();
                        a->velocityCommand = 0;  // an axis on its way decelerates and stops
                    }
                }
                return "*";
            case CommandId::Await:
                if (velocityMode)
                    return "*";  // no end of motion to wait for: it would block the input
                await(lock);
                return "";
            case CommandId::Reset:
                reset(lock);
                return "";
            case CommandId::Echo:
                return echoReply(echo);
            case CommandId::EchoEnable:
                echo = true;
                return "*";
            case CommandId::EchoDisable:
                echo = false;
                return "*";
            case CommandId::Feedback:
                return feedbackReply(verbose);
            case CommandId::Verbose:
                verbose = true;
                return "*";
            case CommandId::Terse:
                verbose = false;
                return "*";
            case CommandId::Version:
                return std::string(kVersionText);
            case CommandId::SaveSettings:
                for (Axis1* a : {&pan, &tilt})
                    a->saved = {a->speed, a->acceleration, a->base, a->upper, a->lower};
                return "*";
            case CommandId::RestoreSaved:
            case CommandId::RestoreFactory:
                for (Axis1* a : {&pan, &tilt}) {
                    const Axis1::Saved s = cmd.spec->id == CommandId::RestoreSaved
                                               ? a->saved
                                               : Axis1::Saved{1000, 2000, 1000, 2902, 31};
                    a->speed = s.speed;
                    a->acceleration = s.acceleration;
                    a->base = s.base;
                    a->upper = s.upper;
                    a->lower = s.lower;
                }
                return "*";
        }
        return std::string(kIllegalCommand);
    }

    // Waits, in clock time, while `busy()` holds; the mutex is free meanwhile.
    template <typename Busy>
    void waitWhile(std::unique_lock<std::mutex>& lock, Busy busy) {
        while (!stopping && busy()) {
            lock.unlock();
            clock.sleepFor(std::chrono::milliseconds(2));
            lock.lock();
            advance();
        }
    }

    void await(std::unique_lock<std::mutex>& lock) {
        for (Axis1* a : {&pan, &tilt}) {
            if (a->pending)
                a->target = *std::exchange(a->pending, std::nullopt);
        }
        advance();
        waitWhile(lock, [&] { return pan.moving() || tilt.moving(); });
        lock.unlock();
        reply("*");
        lock.lock();
    }

    // R: tilt to one stop and the other, then pan likewise, then home; "!T!T!P!P*".
    void reset(std::unique_lock<std::mutex>& lock) {
        advance();
        resetting = true;
        pan.pending.reset();
        tilt.pending.reset();
        struct Leg {
            Axis1* axis;
            long to;
            const char* token;
        };
        const Leg legs[] = {{&tilt, tilt.stopMax, "!T"},
                            {&tilt, tilt.stopMin, "!T"},
                            {&pan, pan.stopMax, "!P"},
                            {&pan, pan.stopMin, "!P"},
                            {nullptr, 0, "*\r\n"}};
        const Duration legTime = fromSeconds(config.resetSeconds / 5.0);
        for (const Leg& leg : legs) {
            const TimePoint legStart = clock.now();
            const double panFrom = pan.position, tiltFrom = tilt.position;
            for (;;) {
                const double f =
                    std::min(1.0, toSeconds(clock.now() - legStart) / toSeconds(legTime));
                if (leg.axis != nullptr) {
                    leg.axis->position =
                        (leg.axis == &pan ? panFrom : tiltFrom) +
                        f * (static_cast<double>(leg.to) - (leg.axis == &pan ? panFrom : tiltFrom));
                } else {
                    pan.position = panFrom * (1 - f);
                    tilt.position = tiltFrom * (1 - f);
                }
                if (f >= 1.0 || stopping)
                    break;
                lock.unlock();
                clock.sleepFor(std::chrono::milliseconds(5));
                lock.lock();
            }
            if (stopping)
                break;
            if (leg.axis == nullptr) {
                // Done before the final "*" leaves, so whoever reads it sees the new state.
                measureLimits();
                for (Axis1* a : {&pan, &tilt}) {
                    a->position = 0;
                    a->velocity = 0;
                    a->target = 0;
                    a->velocityCommand = 0;
                }
                resetting = false;
                ++resets;
                lastUpdate = clock.now();
            }
            lock.unlock();
            wire.writeImmediate(leg.token);
            lock.lock();
        }
        resetting = false;
        emitEvent("reset done; limits measured: pan " + std::to_string(pan.minLimit) + ".." +
                  std::to_string(pan.maxLimit) + ", tilt " + std::to_string(tilt.minLimit) + ".." +
                  std::to_string(tilt.maxLimit) + " positions");
    }

    void run() {
        std::string token;
        while (!stopping) {
            std::string input;
            try {
                input = pty.master().read(256, std::chrono::milliseconds(10));
            } catch (const std::exception&) {
                clock.sleepFor(std::chrono::milliseconds(10));
                continue;
            }
            std::unique_lock lock(mutex);
            advance();
            for (const char c : input) {
                if (echo) {
                    lock.unlock();
                    wire.writeImmediate(std::string(1, c));
                    lock.lock();
                }
                if (c == ' ' || c == '\r' || c == '\n') {
                    if (token.empty())
                        continue;
                    advance();
                    const std::string answer = serve(token, lock);
                    emitEvent(token + " -> " + (answer.empty() ? std::string("*") : answer));
                    token.clear();
                    if (!answer.empty()) {
                        lock.unlock();
                        reply(answer);
                        lock.lock();
                    }
                } else if (token.size() < 64) {
                    token.push_back(c);
                }
            }
        }
    }
};

namespace {

const SimulatorConfig& checked(const SimulatorConfig& config) {
    for (double zero : {config.panZeroDeg, config.tiltZeroDeg}) {
        if (!(std::isfinite(zero) && std::fabs(zero) <= 5))
            throw std::invalid_argument(
                "PTU simulator: an encoder zero offset must be within +-5 deg");
    }
    return config;
}

}  // namespace

Simulator::Simulator(SimulatorConfig config, Clock& clock,
                     std::optional<std::filesystem::path> link)
    : impl_(std::make_unique<Impl>(checked(config), clock, std::move(link))) {
    impl_->thread = std::thread([this] { impl_->run(); });
}

Simulator::~Simulator() {
    impl_->stopping = true;
    impl_->thread.join();
}

std::string Simulator::devicePath() const {
    return impl_->pty.devicePath();
}

const SimulatorConfig& Simulator::config() const {
    return impl_->config;
}

SimulatorState Simulator::state() const {
    std::lock_guard lock(impl_->mutex);
    impl_->advance();
    SimulatorState s;
    s.panPosition = impl_->pan.rounded();
    s.tiltPosition = impl_->tilt.rounded();
    const double degPerPosition = impl_->geometry.arcsecPerPosition / 3600.0;
    s.panDeg = s.panPosition * degPerPosition + impl_->config.panZeroDeg;
    s.tiltDeg = s.tiltPosition * degPerPosition + impl_->config.tiltZeroDeg;
    s.panTarget = impl_->pan.target;
    s.tiltTarget = impl_->tilt.target;
    s.panMin = impl_->pan.minLimit;
    s.panMax = impl_->pan.maxLimit;
    s.tiltMin = impl_->tilt.minLimit;
    s.tiltMax = impl_->tilt.maxLimit;
    s.panSpeed = impl_->pan.speed;
    s.tiltSpeed = impl_->tilt.speed;
    s.moving = impl_->pan.moving() || impl_->tilt.moving() || impl_->resetting;
    s.resetting = impl_->resetting;
    s.echo = impl_->echo;
    s.verbose = impl_->verbose;
    s.limitsEnabled = impl_->limitsEnabled;
    s.slaved = impl_->slaved;
    s.velocityMode = impl_->velocityMode;
    s.commandsServed = impl_->commandsServed;
    s.resets = impl_->resets;
    return s;
}

void Simulator::injectAsync(const std::string& tokens) {
    impl_->wire.writeImmediate(tokens);
}

void Simulator::setEventSink(std::function<void(const std::string&)> sink) {
    std::lock_guard lock(impl_->mutex);
    impl_->sink = std::move(sink);
}

}  // namespace rosa::ptu
