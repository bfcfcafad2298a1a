#include "rosa/ptu/driver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rosa::ptu {

using namespace std::chrono_literals;
using Ms = std::chrono::milliseconds;
using SteadyTime = std::chrono::steady_clock;

namespace {

std::string degText(double deg) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", deg);
    return buf;
}

std::string printable(std::string_view bytes) {
    std::string out;
    for (const char c : bytes) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\r') {
            out += "\\r";
        } else if (c == '\n') {
            out += "\\n";
        } else if (u < 0x20 || u > 0x7e) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", u);
            out += buf;
        } else {
            out.push_back(c);
        }
    }
    return out;
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r' || s.back() == '\n'))
        s.pop_back();
    std::size_t i = 0;
    while (i < s.size() && (s[i] == ' ' || s[i] == '\r' || s[i] == '\n'))
        ++i;
    return s.substr(i);
}

// Rethrows the exception being handled with `note` appended, keeping its type.
[[noreturn]] void rethrowWithNote(const std::string& note) {
    try {
        throw;
    } catch (const TimeoutError& e) {
        throw TimeoutError(e.what() + note);
    } catch (const LinkLostError& e) {
        throw LinkLostError(e.what() + note);
    } catch (const ProtocolError& e) {
        throw ProtocolError(e.what() + note);
    } catch (const LimitError& e) {
        throw LimitError(e.what() + note);
    } catch (const ControllerError& e) {
        throw ControllerError(e, note);
    } catch (const PtuError& e) {
        throw PtuError(e.what() + note);
    }
}

constexpr int kReadsToAgree = 5;  // reads of one axis before its position counts as unknown

}  // namespace

std::string_view speedModeName(SpeedMode mode) {
    switch (mode) {
        case SpeedMode::Independent:
            return "independent";
        case SpeedMode::Velocity:
            return "velocity";
        case SpeedMode::Unknown:
            break;
    }
    return "unknown";
}

Driver::Driver(Opener open, DriverOptions options) : open_(std::move(open)), options_(options) {}

std::unique_ptr<Driver> Driver::openPort(const std::string& path, DriverOptions options) {
    auto driver = std::make_unique<Driver>(
        [path] { return serial::openSerialPort(path, serial::ptuSerialSettings()); }, options);
    driver->connect();
    return driver;
}

void Driver::connect() {
    std::lock_guard lock(mutex_);
    stream_.reset();
    pending_.clear();
    stream_ = open_();
    description_ = stream_->description();
    try {
        startUp();
    } catch (const serial::LinkLostError& e) {
        stream_.reset();
        throw LinkLostError(std::string("PTU link lost during start-up: ") + e.what());
    } catch (...) {
        stream_.reset();
        throw;
    }
}

bool Driver::isConnected() const {
    std::lock_guard lock(mutex_);
    return stream_ != nullptr;
}

void Driver::disconnect() {
    std::lock_guard lock(mutex_);
    stream_.reset();
    pending_.clear();
}

std::string Driver::description() const {
    std::lock_guard lock(mutex_);
    return description_;
}

void Driver::drain(Ms quiet, Ms atMost) {
    const auto end = SteadyTime::now() + atMost;
    while (SteadyTime::now() < end) {
        if (stream_->read(256, quiet).empty())
            break;
    }
    pending_.clear();
}

void Driver::startUp() {
    // 1. Whatever sits in the line (reset output, replies to someone else's commands).
    stream_->discardInput();
    drain(150ms, 1500ms);
    // 2. Echo off. The ED is itself echoed if echo was on; read up to its reply.
    stream_->write(formatCommand(CommandId::EchoDisable, std::nullopt));
    std::string heard;
    bool answered = false;
    const auto end = SteadyTime::now() + options_.replyTimeout;
    while (!answered && SteadyTime::now() < end) {
        const std::string got = stream_->read(256, 50ms);
        heard += got;
        pending_ += got;
        std::size_t eol;
        while ((eol = pending_.find("\r\n")) != std::string::npos) {
            const std::string line = pending_.substr(0, eol);
            pending_.erase(0, eol + 2);
            const auto reply = parseReply(line, "ED");
            if (reply && reply->ok)
                answered = true;
        }
    }
    if (heard.empty()) {
        throw TimeoutError("no answer at all from the PTU on " + description_ + " within " +
                           std::to_string(options_.replyTimeout.count()) +
                           " ms: is it powered, connected, and set to 9600 8N1?");
    }
    if (!answered) {
        throw ProtocolError("garbage from " + description_ + " instead of a PTU reply to ED: \"" +
                            printable(heard.substr(0, 60)) +
                            "\" (wrong baud rate, or not a PTU-46?)");
    }
    drain(100ms, 1000ms);
    // 3. Terse replies: exactly "*".
    const Reply terse =
        transact(formatCommand(CommandId::Terse, std::nullopt), options_.replyTimeout);
    if (!terse.ok || !terse.text.empty()) {
        throw ProtocolError("the PTU on " + description_ + " answered FT with \"" +
                            printable(terse.line) + "\" instead of \"*\"");
    }
    // 4. Independent speed control: a unit left in pure velocity mode (CV) by another
    //    program would take our speeds as signed velocities. Firmware without speed-control
    //    modes answers "! Illegal command", and is independent anyway.
    const Reply independent =
        transact(formatCommand(CommandId::SpeedIndependent, std::nullopt), options_.replyTimeout);
    if (!independent.ok && independent.text.find("Illegal command") == std::string::npos)
        throw ControllerError("CI", independent.text);
    commandedPan_.reset();
    commandedTilt_.reset();
    readInfo();
}

void Driver::readInfo() {
    // Every number kept is read until two reads agree: a resolution that lost a digit on the
    // line would put every later move in the wrong place.
    // And every number is range-checked before anything uses it (kReportedBounds): a
    // resolution of 1e308 would turn 30 degrees into position 0, an acceleration of 0 or
    // limits of 1e9 into waits of weeks.
    const ReportedBounds& b = kReportedBounds;
    const auto refuse = [](const std::string& command, double value, const std::string& what,
                           const std::string& accepted) {
        char text[40];
        std::snprintf(text, sizeof text, "%.10g", value);
        throw ProtocolError("the PTU reported " + what + " '" + trim(command) + "' of " + text +
                            ", outside the accepted " + accepted +
                            "; not used, the driver stays unconnected (a faulty unit, or not a "
                            "PTU-46: docs/ptu-protocol.md)");
    };
    const auto inRange = [&](CommandId id, Axis a, double lo, double hi, const std::string& what,
                             const std::string& unit) {
        const std::string command = formatCommand(id, a);
        const double v = agreedReal(command);
        if (!std::isfinite(v) || v < lo || v > hi) {
            char accepted[80];
            std::snprintf(accepted, sizeof accepted, "%.10g…%.10g %s", lo, hi, unit.c_str());
            refuse(command, v, what, accepted);
        }
        return v;
    };
    auto readAxis = [&](Axis a, AxisInfo& info) {
        const bool pan = a == Axis::Pan;
        info.arcsecPerPosition =
            inRange(CommandId::Resolution, a, b.minArcsecPerPosition, b.maxArcsecPerPosition,
                    "a resolution", "arc-seconds per position");
        // Limits: no further than kReportedBounds' angles, at this resolution.
        const double maxDeg = pan ? b.maxPanDeg : b.maxTiltDeg;
        const double most = std::floor(maxDeg * 3600.0 / info.arcsecPerPosition);
        info.minPosition = std::lround(
            inRange(CommandId::MinPosition, a, -most, 0, "a minimum position", "positions"));
        info.maxPosition = std::lround(
            inRange(CommandId::MaxPosition, a, 0, most, "a maximum position", "positions"));
        if (info.minPosition >= info.maxPosition) {
            refuse(formatCommand(CommandId::MaxPosition, a), static_cast<double>(info.maxPosition),
                   "a maximum position",
                   "range above the minimum " + std::to_string(info.minPosition));
        }
        const auto speed = [&](CommandId id, const std::string& what) {
            return std::lround(inRange(id, a, static_cast<double>(b.minSpeed),
                                       static_cast<double>(b.maxSpeed), what, "positions/s"));
        };
        info.speed = speed(CommandId::Speed, "a speed");
        info.acceleration = std::lround(
            inRange(CommandId::Acceleration, a, static_cast<double>(b.minAcceleration),
                    static_cast<double>(b.maxAcceleration), "an acceleration", "positions/s²"));
        info.baseSpeed = speed(CommandId::BaseSpeed, "a base speed");
        info.upperSpeed = speed(CommandId::UpperSpeed, "an upper speed bound");
        info.lowerSpeed = speed(CommandId::LowerSpeed, "a lower speed bound");
        if (info.lowerSpeed > info.upperSpeed || info.speed < info.lowerSpeed ||
            info.speed > info.upperSpeed) {
            refuse(formatCommand(CommandId::Speed, a), static_cast<double>(info.speed), "a speed",
                   "bounds it reported, " + std::to_string(info.lowerSpeed) + "…" +
                       std::to_string(info.upperSpeed) + " positions/s");
        }
    };
    PtuInfo info;
    readAxis(Axis::Pan, info.pan);
    readAxis(Axis::Tilt, info.tilt);
    info.softLimitsEnabled =
        transactOk(formatCommand(CommandId::Limits, std::nullopt), options_.replyTimeout)
            .text.find("ENABLED") != std::string::npos;
    const Reply mode =
        transact(formatCommand(CommandId::SpeedMode, std::nullopt), options_.replyTimeout);
    info.speedMode = !mode.ok                                          ? SpeedMode::Unknown
                     : mode.text.find("VELOCITY") != std::string::npos ? SpeedMode::Velocity
                                                                       : SpeedMode::Independent;
    info.firmware =
        transactOk(formatCommand(CommandId::Version, std::nullopt), options_.replyTimeout).text;
    info_ = info;
}

void Driver::linkLost(const std::string& what) {
    stream_.reset();
    pending_.clear();
    throw LinkLostError("PTU link lost (" + description_ + "): " + what +
                        "; the next command tries to open it again");
}

void Driver::ensureConnected() {
    if (stream_)
        return;
    try {
        connect();
    } catch (const serial::OpenError& e) {
        throw LinkLostError(std::string("PTU not reachable: ") + e.what());
    }
}

std::string Driver::readLine(Ms timeout, const std::string& command) {
    const auto end = SteadyTime::now() + timeout;
    for (;;) {
        const auto eol = pending_.find("\r\n");
        if (eol != std::string::npos) {
            std::string line = pending_.substr(0, eol);
            pending_.erase(0, eol + 2);
            return line;
        }
        const auto left = std::chrono::duration_cast<Ms>(end - SteadyTime::now());
        if (left <= 0ms) {
            const std::string partial = pending_;
            pending_.clear();
            throw TimeoutError(
                "no reply from the PTU to '" + trim(command) + "' within " +
                std::to_string(timeout.count()) + " ms" +
                (partial.empty() ? std::string() : " (partial: \"" + printable(partial) + "\")"));
        }
        pending_ += stream_->read(256, std::min<Ms>(left, 100ms));
    }
}

Reply Driver::transact(const std::string& command, Ms timeout) {
    std::lock_guard lock(mutex_);
    ensureConnected();
    try {
        // A reply that came too late for an earlier command must not answer this one.
        stream_->discardInput();
        pending_.clear();
        std::string wire = command;
        if (wire.empty() || (wire.back() != ' ' && wire.back() != '\r'))
            wire.push_back(' ');
        stream_->write(wire);
        const std::string sent = trim(command);
        for (;;) {
            const std::string line = readLine(timeout, command);
            if (trim(stripAsyncTokens(line)).empty() || trim(stripAsyncTokens(line)) == sent)
                continue;
            auto reply = parseReply(line, sent);
            if (!reply) {
                throw ProtocolError("garbage from the PTU in reply to '" + sent + "': \"" +
                                    printable(line) + "\"");
            }
            return *reply;
        }
    } catch (const serial::LinkLostError& e) {
        linkLost(e.what());
    }
}

Reply Driver::transactOk(const std::string& command, Ms timeout) {
    Reply reply = transact(command, timeout);
    if (!reply.ok)
        throw ControllerError(trim(command), reply.text);
    return reply;
}

namespace {

// A whole number the PTU sent, refused before lround() when it is no count of positions
// (lround of 1e300 is undefined).
long wholeReply(double value, const std::string& command) {
    if (!std::isfinite(value) || std::fabs(value) > 1e9) {
        char text[40];
        std::snprintf(text, sizeof text, "%.10g", value);
        throw ProtocolError("the PTU answered '" + trim(command) + "' with " + text +
                            ", not a number of positions");
    }
    return std::lround(value);
}

}  // namespace

long Driver::queryNumber(const std::string& command) {
    return wholeReply(queryReal(command), command);
}

long Driver::agreedNumber(const std::string& command) {
    return wholeReply(agreedReal(command), command);
}

long Driver::reportedPosition(Axis axis, double value, const std::string& command) const {
    const long positions = wholeReply(value, command);
    const double deg = toDegrees(axis, positions);
    const double most = axis == Axis::Pan ? kReportedBounds.maxPanDeg : kReportedBounds.maxTiltDeg;
    if (std::fabs(deg) > most) {
        throw ProtocolError("the PTU reported " + std::string(axis == Axis::Pan ? "pan" : "tilt") +
                            " position " + std::to_string(positions) + " for '" + trim(command) +
                            "' (" + degText(deg) + "°), beyond ±" + degText(most) +
                            "°: not a position this unit can be at");
    }
    return positions;
}

double Driver::agreedReal(const std::string& command) {
    bool havePrevious = false;  // the read before this one succeeded
    double previous = 0;
    std::string heard, lastError;
    for (int i = 0; i < kReadsToAgree; ++i) {
        try {
            const double value = queryReal(command);
            if (havePrevious && previous == value)
                return value;
            havePrevious = true;
            previous = value;
            char text[32];
            std::snprintf(text, sizeof text, "%.10g", value);
            heard += (heard.empty() ? "" : ", ") + std::string(text);
        } catch (const LinkLostError&) {
            throw;
        } catch (const TimeoutError& e) {
            havePrevious = false;  // agreeing reads must be successive
            lastError = e.what();
        } catch (const ProtocolError& e) {
            havePrevious = false;
            lastError = e.what();
        }
    }
    throw ProtocolError("no two successive replies to '" + trim(command) + "' agreed in " +
                        std::to_string(kReadsToAgree) + " reads (heard " +
                        (heard.empty() ? std::string("nothing usable") : heard) + ")" +
                        (lastError.empty() ? std::string() : "; last error: " + lastError) +
                        ": the line is losing bytes");
}

double Driver::queryReal(const std::string& command) {
    const Reply reply = transactOk(command, options_.replyTimeout);
    const auto value = replyNumber(reply.text);
    if (!value) {
        throw ProtocolError("the PTU answered '" + trim(command) + "' without a number: \"" +
                            printable(reply.line) + "\"");
    }
    return *value;
}

PtuInfo Driver::info() const {
    std::lock_guard lock(mutex_);
    return info_;
}

long Driver::toPositions(Axis axis, double degrees) const {
    std::lock_guard lock(mutex_);
    const AxisInfo& a = axis == Axis::Pan ? info_.pan : info_.tilt;
    const double sign = axis == Axis::Pan ? options_.panSign : 1.0;
    return std::lround(sign * degrees / a.degreesPerPosition());
}

double Driver::toDegrees(Axis axis, long positions) const {
    std::lock_guard lock(mutex_);
    const AxisInfo& a = axis == Axis::Pan ? info_.pan : info_.tilt;
    const double sign = axis == Axis::Pan ? options_.panSign : 1.0;
    return sign * static_cast<double>(positions) * a.degreesPerPosition();
}

AngleRange Driver::panRange() const {
    std::lock_guard lock(mutex_);
    double lo = toDegrees(Axis::Pan, info_.pan.minPosition);
    double hi = toDegrees(Axis::Pan, info_.pan.maxPosition);
    if (lo > hi)
        std::swap(lo, hi);
    if (!info_.softLimitsEnabled)
        return options_.limits.pan;
    return {std::max(lo, options_.limits.pan.min), std::min(hi, options_.limits.pan.max)};
}

AngleRange Driver::tiltRange() const {
    std::lock_guard lock(mutex_);
    const double lo = toDegrees(Axis::Tilt, info_.tilt.minPosition);
    const double hi = toDegrees(Axis::Tilt, info_.tilt.maxPosition);
    if (!info_.softLimitsEnabled)
        return options_.limits.tilt;
    return {std::max(lo, options_.limits.tilt.min), std::min(hi, options_.limits.tilt.max)};
}

void Driver::checkTarget(Axis axis, double degrees) const {
    const std::string name = axis == Axis::Pan ? "pan" : "tilt";
    if (!std::isfinite(degrees))
        throw LimitError(name + " target is not a number; nothing was sent");
    const AngleRange suite = axis == Axis::Pan ? options_.limits.pan : options_.limits.tilt;
    if (!suite.contains(degrees)) {
        throw LimitError(name + " " + degText(degrees) + "° is outside the suite's limits " +
                         degText(suite.min) + "…" + degText(suite.max) + "°; nothing was sent");
    }
    const AxisInfo& a = axis == Axis::Pan ? info_.pan : info_.tilt;
    const long positions = toPositions(axis, degrees);
    if (info_.softLimitsEnabled && (positions < a.minPosition || positions > a.maxPosition)) {
        const AngleRange range = axis == Axis::Pan ? panRange() : tiltRange();
        throw LimitError(name + " " + degText(degrees) + "° is outside the PTU's limits " +
                         degText(range.min) + "…" + degText(range.max) + "° (positions " +
                         std::to_string(a.minPosition) + "…" + std::to_string(a.maxPosition) +
                         "); nothing was sent");
    }
}

Angles Driver::position() {
    std::lock_guard lock(mutex_);
    const auto read = [&](Axis a) {
        const std::string command = formatCommand(CommandId::Position, a);
        return toDegrees(a, reportedPosition(a, queryReal(command), command));
    };
    const double p = read(Axis::Pan);
    return {p, read(Axis::Tilt)};
}

Angles Driver::target() {
    std::lock_guard lock(mutex_);
    const auto read = [&](Axis a) {
        const std::string command = formatCommand(CommandId::Offset, a);
        return toDegrees(a, reportedPosition(a, queryReal(command), command));
    };
    const double p = read(Axis::Pan);
    return {p, read(Axis::Tilt)};
}

Angles Driver::verifiedPosition() {
    std::lock_guard lock(mutex_);
    const auto read = [&](Axis a) {
        const std::string command = formatCommand(CommandId::Position, a);
        return toDegrees(a, reportedPosition(a, agreedReal(command), command));
    };
    const double p = read(Axis::Pan);
    return {p, read(Axis::Tilt)};
}

bool Driver::isMoving() {
    std::lock_guard lock(mutex_);
    for (Axis a : {Axis::Pan, Axis::Tilt}) {
        if (queryNumber(formatCommand(CommandId::Position, a)) !=
            queryNumber(formatCommand(CommandId::Offset, a))) {
            return true;
        }
    }
    return false;
}

void Driver::moveTo(std::optional<double> panDeg, std::optional<double> tiltDeg) {
    std::lock_guard lock(mutex_);
    ensureConnected();
    if (panDeg)
        checkTarget(Axis::Pan, *panDeg);
    if (tiltDeg)
        checkTarget(Axis::Tilt, *tiltDeg);
    bool accepted = false;  // an earlier axis's target was taken: that axis is moving
    const auto send = [&](Axis axis, double degrees) {
        const long positions = toPositions(axis, degrees);
        try {
            transactOk(formatCommand(CommandId::Position, axis, positions), options_.replyTimeout);
        } catch (const ControllerError&) {
            if (!accepted)
                throw;  // refused: this command moved nothing
            rethrowWithNote("; the pan target was accepted: the PTU may be moving");
        } catch (const PtuError&) {
            // The command went out; whether the reply was lost or garbled, it may have
            // been executed.
            rethrowWithNote("; the " + std::string(axis == Axis::Pan ? "pan" : "tilt") +
                            " command may have reached the PTU: the PTU may be moving");
        }
        (axis == Axis::Pan ? commandedPan_ : commandedTilt_) = positions;
        accepted = true;
    };
    if (panDeg)
        send(Axis::Pan, *panDeg);
    if (tiltDeg)
        send(Axis::Tilt, *tiltDeg);
}

void Driver::moveBy(std::optional<double> panDeg, std::optional<double> tiltDeg) {
    std::lock_guard lock(mutex_);
    const Angles now = verifiedPosition();  // a wrong read here would move to a wrong place
    moveTo(panDeg ? std::optional<double>(now.panDeg + *panDeg) : std::nullopt,
           tiltDeg ? std::optional<double>(now.tiltDeg + *tiltDeg) : std::nullopt);
}

Ms Driver::defaultAwaitTimeout() const {
    return awaitBound(std::nullopt);
}

Ms Driver::awaitBound(std::optional<Ms> timeout) const {
    std::lock_guard lock(mutex_);
    if (timeout)
        return std::clamp(*timeout, Ms(0), kMaxAwait);
    if (options_.awaitTimeout > 0ms)
        return std::min(options_.awaitTimeout, kMaxAwait);
    // From the values read at start-up, each range-checked (readInfo): the whole range at the
    // target speed, plus the ramps up and down.
    double worst = 0;
    for (const AxisInfo* a : {&info_.pan, &info_.tilt}) {
        const double range = static_cast<double>(a->maxPosition - a->minPosition);
        const double speed = static_cast<double>(std::max<long>(1, a->speed));
        const double acceleration = static_cast<double>(std::max<long>(1, a->acceleration));
        worst = std::max(worst, range / speed + 2.0 * speed / acceleration);
    }
    const double ms = std::min(worst * 1500.0 + 3000.0, static_cast<double>(kMaxAwait.count()));
    return Ms(static_cast<long long>(ms));
}

void Driver::awaitMotion(std::optional<Ms> timeout) {
    std::lock_guard lock(mutex_);
    ensureConnected();
    try {
        transactOk(formatCommand(CommandId::Await, std::nullopt), awaitBound(timeout));
    } catch (const PtuError&) {
        rethrowWithNote("; the end of the motion was not confirmed: the PTU may be moving");
    }
}

Angles Driver::awaitArrival(std::optional<Ms> timeout) {
    std::lock_guard lock(mutex_);
    awaitMotion(timeout);
    try {
        const struct {
            Axis axis;
            std::optional<long> commanded;
        } axes[] = {{Axis::Pan, commandedPan_}, {Axis::Tilt, commandedTilt_}};
        long at[2] = {0, 0};
        for (int i = 0; i < 2; ++i) {
            const Axis axis = axes[i].axis;
            const std::string name = axis == Axis::Pan ? "pan" : "tilt";
            const std::string positionCommand = formatCommand(CommandId::Position, axis);
            const std::string targetCommand = formatCommand(CommandId::Offset, axis);
            at[i] = reportedPosition(axis, agreedReal(positionCommand), positionCommand);
            const long target = reportedPosition(axis, agreedReal(targetCommand), targetCommand);
            if (axes[i].commanded && target != *axes[i].commanded) {
                throw PtuError("the PTU's " + name + " target is " +
                               degText(toDegrees(axis, target)) + "° (position " +
                               std::to_string(target) + "), not the " +
                               degText(toDegrees(axis, *axes[i].commanded)) + "° (" +
                               std::to_string(*axes[i].commanded) + ") that was commanded");
            }
            if (at[i] != target) {
                throw PtuError("the PTU did not arrive: " + name + " is at " +
                               degText(toDegrees(axis, at[i])) + "° (position " +
                               std::to_string(at[i]) + "), its target is " +
                               degText(toDegrees(axis, target)) + "° (" + std::to_string(target) +
                               ")");
            }
        }
        return {toDegrees(Axis::Pan, at[0]), toDegrees(Axis::Tilt, at[1])};
    } catch (const PtuError&) {
        rethrowWithNote("; the arrival could not be verified: the PTU may be moving");
    }
}

void Driver::setMode(ExecutionMode mode) {
    transactOk(
        formatCommand(mode == ExecutionMode::Slaved ? CommandId::Slaved : CommandId::Immediate,
                      std::nullopt),
        options_.replyTimeout);
}

void Driver::setSpeed(std::optional<double> panDegPerSec, std::optional<double> tiltDegPerSec) {
    std::lock_guard lock(mutex_);
    ensureConnected();
    std::optional<long> values[2];
    const std::optional<double> wanted[2] = {panDegPerSec, tiltDegPerSec};
    for (int i = 0; i < 2; ++i) {
        if (!wanted[i])
            continue;
        const Axis axis = i == 0 ? Axis::Pan : Axis::Tilt;
        AxisInfo& a = i == 0 ? info_.pan : info_.tilt;
        const double exact = std::fabs(*wanted[i]) / a.degreesPerPosition();
        // Checked before lround(): NaN or 1e300 has no long.
        const long v = std::isfinite(exact) && exact <= static_cast<double>(a.upperSpeed) + 1
                           ? std::lround(exact)
                           : a.upperSpeed + 1;
        if (v < a.lowerSpeed || v > a.upperSpeed) {
            throw LimitError(std::string(axisName(axis)) + " speed " + degText(*wanted[i]) +
                             "°/s (" + std::to_string(v) +
                             " positions/s) is outside the PTU's bounds " +
                             std::to_string(a.lowerSpeed) + "…" + std::to_string(a.upperSpeed) +
                             " positions/s; nothing was sent");
        }
        values[i] = v;
    }
    for (int i = 0; i < 2; ++i) {
        if (!values[i])
            continue;
        const Axis axis = i == 0 ? Axis::Pan : Axis::Tilt;
        transactOk(formatCommand(CommandId::Speed, axis, *values[i]), options_.replyTimeout);
        (i == 0 ? info_.pan : info_.tilt).speed = *values[i];
    }
}

void Driver::setAcceleration(std::optional<double> panDegPerSec2,
                             std::optional<double> tiltDegPerSec2) {
    std::lock_guard lock(mutex_);
    ensureConnected();
    const std::optional<double> wanted[2] = {panDegPerSec2, tiltDegPerSec2};
    for (const auto& w : wanted) {
        if (w && (!std::isfinite(*w) || *w <= 0))
            throw LimitError("acceleration must be positive; nothing was sent");
    }
    for (int i = 0; i < 2; ++i) {
        if (!wanted[i])
            continue;
        const Axis axis = i == 0 ? Axis::Pan : Axis::Tilt;
        AxisInfo& a = i == 0 ? info_.pan : info_.tilt;
        const double exact = *wanted[i] / a.degreesPerPosition();
        const ReportedBounds& b = kReportedBounds;
        if (exact < static_cast<double>(b.minAcceleration) - 0.5 ||
            exact > static_cast<double>(b.maxAcceleration)) {
            throw LimitError(std::string(axisName(axis)) + " acceleration " + degText(*wanted[i]) +
                             "°/s² is outside " + std::to_string(b.minAcceleration) + "…" +
                             std::to_string(b.maxAcceleration) +
                             " positions/s² (what the driver accepts from the unit); nothing was "
                             "sent");
        }
        const long v = std::max(b.minAcceleration, std::lround(exact));
        transactOk(formatCommand(CommandId::Acceleration, axis, v), options_.replyTimeout);
        a.acceleration = v;
    }
}

void Driver::halt(std::optional<Axis> axis) {
    transactOk(formatCommand(CommandId::Halt, axis), options_.replyTimeout);
}

void Driver::reset() {
    std::lock_guard lock(mutex_);
    transactOk(formatCommand(CommandId::Reset, std::nullopt), options_.resetTimeout);
    commandedPan_.reset();  // the reset ends at home
    commandedTilt_.reset();
    rereadInfo();  // the limits were measured again
}

void Driver::rereadInfo() {
    try {
        readInfo();
    } catch (const PtuError&) {
        // Values that fail their checks are not kept, and neither is the link: the next call
        // connects again and checks them again.
        stream_.reset();
        pending_.clear();
        throw;
    }
}

void Driver::setSoftLimits(bool enabled) {
    std::lock_guard lock(mutex_);
    transactOk(
        formatCommand(enabled ? CommandId::LimitsEnable : CommandId::LimitsDisable, std::nullopt),
        options_.replyTimeout);
    info_.softLimitsEnabled = enabled;
}

void Driver::flushInput() {
    std::lock_guard lock(mutex_);
    ensureConnected();
    try {
        stream_->discardInput();
        drain(50ms, 500ms);
    } catch (const serial::LinkLostError& e) {
        linkLost(e.what());
    }
}

std::string Driver::raw(const std::string& command, std::optional<Ms> timeout) {
    std::lock_guard lock(mutex_);
    const std::string text = trim(command);
    if (text.empty())
        throw PtuError("empty command");
    if (text.find_first_of(" \r\n") != std::string::npos) {
        throw PtuError("one command at a time, without spaces: '" + text + "'");
    }
    Ms wait = options_.replyTimeout;
    const ParsedCommand parsed = parseCommand(text);
    if (parsed.spec != nullptr && parsed.spec->id == CommandId::SpeedVelocity) {
        throw LimitError("'" + text +
                         "' (pure velocity mode) is refused: an axis running at a speed stops "
                         "only at the controller's limits, not the suite's; nothing was sent");
    }
    if (parsed.spec != nullptr && parsed.value) {
        // A speed or acceleration the driver would refuse to read back at the next start-up
        // (kReportedBounds) is not set either: it would lock the unit out of the suite.
        const ReportedBounds& b = kReportedBounds;
        const auto id = parsed.spec->id;
        const bool speed = id == CommandId::Speed || id == CommandId::BaseSpeed ||
                           id == CommandId::UpperSpeed || id == CommandId::LowerSpeed;
        const bool acceleration = id == CommandId::Acceleration;
        const long v = *parsed.value;
        if ((speed && (v < b.minSpeed || v > b.maxSpeed)) ||
            (acceleration && (v < b.minAcceleration || v > b.maxAcceleration))) {
            throw LimitError("'" + text + "' is outside " +
                             (speed ? std::to_string(b.minSpeed) + "…" +
                                          std::to_string(b.maxSpeed) + " positions/s"
                                    : std::to_string(b.minAcceleration) + "…" +
                                          std::to_string(b.maxAcceleration) + " positions/s²") +
                             " (what the driver accepts from the unit); nothing was sent");
        }
    }
    if (parsed.spec != nullptr && parsed.spec->id == CommandId::Reset)
        wait = options_.resetTimeout;
    if (parsed.spec != nullptr && parsed.spec->id == CommandId::Await)
        wait = defaultAwaitTimeout();
    const Reply reply = transact(text, std::min(timeout.value_or(wait), std::max(wait, kMaxAwait)));
    // Keep what the driver knows in step with what the operator changed.
    if (reply.ok && parsed.spec != nullptr && !parsed.illegalArgument) {
        switch (parsed.spec->id) {
            case CommandId::LimitsEnable:
                info_.softLimitsEnabled = true;
                break;
            case CommandId::LimitsDisable:
                info_.softLimitsEnabled = false;
                break;
            case CommandId::Reset:
                commandedPan_.reset();
                commandedTilt_.reset();
                rereadInfo();
                break;
            case CommandId::Position:
                // An operator's own target replaces the driver's.
                if (parsed.value)
                    (parsed.spec->axis == Axis::Pan ? commandedPan_ : commandedTilt_).reset();
                break;
            case CommandId::Offset:
                if (parsed.value)
                    (parsed.spec->axis == Axis::Pan ? commandedPan_ : commandedTilt_).reset();
                break;
            case CommandId::SpeedIndependent:
                info_.speedMode = SpeedMode::Independent;
                break;
            case CommandId::SpeedMode:
                info_.speedMode = reply.text.find("VELOCITY") != std::string::npos
                                      ? SpeedMode::Velocity
                                      : SpeedMode::Independent;
                break;
            default:
                break;
        }
    }
    const std::string mark = reply.ok ? "*" : "!";
    return reply.text.empty() ? mark : mark + " " + reply.text;
}

}  // namespace rosa::ptu
