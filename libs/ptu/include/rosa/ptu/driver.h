#pragma once
// The PTU-46 driver: the controller's protocol (protocol.h) over a ByteStream, with an API
// in degrees. One command in flight at a time; every call is thread-safe.

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "rosa/ptu/protocol.h"
#include "rosa/serial/byte_stream.h"

namespace rosa::ptu {

// --- typed errors --------------------------------------------------------------------------
class PtuError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};
// No (complete) reply within the time-out.
class TimeoutError : public PtuError {
  public:
    using PtuError::PtuError;
};
// Refused before anything was sent: outside the suite's or the controller's limits.
class LimitError : public PtuError {
  public:
    using PtuError::PtuError;
};
// The controller answered "! <text>".
class ControllerError : public PtuError {
  public:
    ControllerError(const std::string& command, std::string text)
        : PtuError("PTU refused '" + command + "': " + text), text_(std::move(text)) {}
    // The same refusal with a note appended to the message.
    ControllerError(const ControllerError& e, const std::string& note)
        : PtuError(e.what() + note), text_(e.text_) {}
    const std::string& text() const { return text_; }

  private:
    std::string text_;
};
// Bytes came back that are not a reply (wrong baud rate, another device, line noise).
class ProtocolError : public PtuError {
  public:
    using PtuError::PtuError;
};
// The device went away; the next call tries to open it again.
class LinkLostError : public PtuError {
  public:
    using PtuError::PtuError;
};

// --- what the driver accepts from the unit -------------------------------------------------
// Every number the PTU reports at start-up (and after a reset) is range-checked before it is
// used; one outside these bounds is a ProtocolError naming the command and the value, and
// the driver stays unconnected (docs/ptu-protocol.md, "Values the driver accepts"). The
// bounds hold both models (46.2857 and 185.1428 arc-seconds per position, factory speeds
// 31..2902 positions/s, 2000 positions/s^2) with room for other units.
struct ReportedBounds {
    double minArcsecPerPosition = 10, maxArcsecPerPosition = 400;  // PR TR
    double maxPanDeg = 180, maxTiltDeg = 90;              // PN PX TN TX and every position read
    long minSpeed = 1, maxSpeed = 20000;                  // PS PB PU PL (and T), positions/s
    long minAcceleration = 50, maxAcceleration = 200000;  // PA TA, positions/s^2
};
inline constexpr ReportedBounds kReportedBounds{};
// The longest any wait for the end of a motion (`A`) may take, whatever was asked.
inline constexpr std::chrono::milliseconds kMaxAwait{300000};

// --- settings ------------------------------------------------------------------------------
struct AngleRange {
    double min = 0, max = 0;
    bool contains(double v) const { return v >= min && v <= max; }
};

// The suite's own limits (thesis 3.1.2), checked before anything is sent.
struct SuiteLimits {
    AngleRange pan{-160.0, 160.0};
    AngleRange tilt{-45.0, 30.0};
};

struct DriverOptions {
    SuiteLimits limits;
    std::chrono::milliseconds replyTimeout{1500};   // an ordinary command
    std::chrono::milliseconds resetTimeout{60000};  // `R` takes tens of seconds
    std::chrono::milliseconds awaitTimeout{0};      // 0: from the range and speeds; <= kMaxAwait
    double panSign = 1.0;                           // -1 if the unit is wired the other way
};

// What the controller told us at start-up (and after each reset).
struct AxisInfo {
    double arcsecPerPosition = 0;
    long minPosition = 0, maxPosition = 0;
    long speed = 0, acceleration = 0, baseSpeed = 0, upperSpeed = 0, lowerSpeed = 0;
    double degreesPerPosition() const { return arcsecPerPosition / 3600.0; }
};

// The controller's speed control mode (C). The driver sets independent mode at start-up
// and never enters pure velocity mode: an axis running at a speed stops only at the
// controller's limits, not at the suite's.
enum class SpeedMode {
    Independent,  // CI: speeds are magnitudes, positions are commanded (what the driver uses)
    Velocity,     // CV: PS/TS are signed speeds the axes run at
    Unknown       // the firmware has no C command (older units: independent only)
};
std::string_view speedModeName(SpeedMode mode);  // "independent", "velocity", "unknown"

struct PtuInfo {
    AxisInfo pan, tilt;
    bool softLimitsEnabled = true;
    SpeedMode speedMode = SpeedMode::Independent;
    std::string firmware;
};

struct Angles {
    double panDeg = 0, tiltDeg = 0;
};

enum class ExecutionMode { Immediate, Slaved };

class Driver {
  public:
    using Opener = std::function<std::unique_ptr<serial::ByteStream>()>;

    // `open` makes the stream (again, after the device came back). Does not talk yet.
    explicit Driver(Opener open, DriverOptions options = {});
    // Opens `path` with the PTU's serial settings and runs connect().
    static std::unique_ptr<Driver> openPort(const std::string& path, DriverOptions options = {});

    // Start-up: drain junk, echo off, terse, then query resolution, limits and speeds.
    // Throws TimeoutError (no answer), ProtocolError (garbage), serial::OpenError.
    void connect();
    bool isConnected() const;
    void disconnect();
    std::string description() const;

    PtuInfo info() const;
    // The effective limits in degrees: the suite's, narrowed by the controller's.
    AngleRange panRange() const;
    AngleRange tiltRange() const;

    Angles position();
    Angles target();  // PO/TO
    // The position read back until two successive reads of each axis agree (a reply that
    // lost a byte on the line can still parse as a wrong number). ProtocolError if they do
    // not agree within a few reads.
    Angles verifiedPosition();
    bool isMoving();  // position differs from target

    // Moves to absolute angles (an axis left empty is not commanded). Both are checked
    // first; if either is refused nothing is sent (LimitError).
    void moveTo(std::optional<double> panDeg, std::optional<double> tiltDeg);
    // Relative to the current position; checked and sent as absolute targets.
    void moveBy(std::optional<double> panDeg, std::optional<double> tiltDeg);
    // Waits (A) until both axes have stopped; in slaved mode this starts the stored moves.
    // The wait is awaitBound(timeout).
    void awaitMotion(std::optional<std::chrono::milliseconds> timeout = std::nullopt);
    // How long awaitMotion(timeout) waits: `timeout`, or options' awaitTimeout, or (neither
    // given) the worst move from the checked limits, speeds and acceleration (the whole range
    // at the target speed plus both ramps) times 1.5 plus 3 s; never more than kMaxAwait.
    std::chrono::milliseconds awaitBound(
        std::optional<std::chrono::milliseconds> timeout = std::nullopt) const;
    // awaitMotion(), then proves the arrival: the verified position must equal the verified
    // target (PO/TO) and the target this driver last commanded. Returns the position; throws
    // PtuError ("did not arrive", or unreliable reads) saying that the PTU may be moving.
    Angles awaitArrival(std::optional<std::chrono::milliseconds> timeout = std::nullopt);

    void setMode(ExecutionMode mode);
    void setSpeed(std::optional<double> panDegPerSec, std::optional<double> tiltDegPerSec);
    void setAcceleration(std::optional<double> panDegPerSec2, std::optional<double> tiltDegPerSec2);
    void halt(std::optional<Axis> axis = std::nullopt);
    // R, with its own time-out; then reads the newly measured limits.
    void reset();
    void setSoftLimits(bool enabled);
    // Discards whatever is waiting in the input (the GUI's "Flush").
    void flushInput();

    // Sends one command as typed and returns the reply line with echo and `!P`/`!T`
    // removed ("* 22", "! Illegal argument"); never throws ControllerError. No limit check:
    // the controller's own soft limits still apply. `CV` (pure velocity mode) is refused
    // with LimitError before anything is sent: it would let an axis run past the suite's
    // limits.
    std::string raw(const std::string& command,
                    std::optional<std::chrono::milliseconds> timeout = std::nullopt);

    // Degrees <-> positions, rounded to the nearest step.
    long toPositions(Axis axis, double degrees) const;
    double toDegrees(Axis axis, long positions) const;

  private:
    Reply transact(const std::string& command, std::chrono::milliseconds timeout);
    Reply transactOk(const std::string& command, std::chrono::milliseconds timeout);
    long queryNumber(const std::string& command);
    long agreedNumber(const std::string& command);
    double agreedReal(const std::string& command);
    double queryReal(const std::string& command);
    // A position the PTU reported, as positions, refused (ProtocolError) beyond kReportedBounds.
    long reportedPosition(Axis axis, double value, const std::string& command) const;
    std::string readLine(std::chrono::milliseconds timeout, const std::string& command);
    void drain(std::chrono::milliseconds quiet, std::chrono::milliseconds atMost);
    void startUp();
    void readInfo();
    void rereadInfo();  // readInfo(); on failure the link is dropped too
    void ensureConnected();
    void checkTarget(Axis axis, double degrees) const;
    std::chrono::milliseconds defaultAwaitTimeout() const;
    [[noreturn]] void linkLost(const std::string& what);

    Opener open_;
    DriverOptions options_;
    mutable std::recursive_mutex mutex_;
    std::unique_ptr<serial::ByteStream> stream_;
    std::string pending_;  // bytes read past the last line
    std::string description_;
    PtuInfo info_;
    std::optional<long> commandedPan_, commandedTilt_;  // the last targets sent, positions
};

}  // namespace rosa::ptu
