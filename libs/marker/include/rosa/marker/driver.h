#pragma once
// The marker board driver: commands to the board over any byte stream (a real RS-232 port,
// the simulator's pty, a scripted stream), replies checked against the protocol.
//
// Every command of the protocol is idempotent (set on, set off, set a level, ask), so a
// command whose reply is lost or garbled is simply sent again, up to `attempts` times.

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "rosa/marker/protocol.h"
#include "rosa/serial/byte_stream.h"

namespace rosa::marker {

// The board answered with an error reply ("!L").
class BoardRefused : public std::runtime_error {
  public:
    BoardRefused(ErrorCode code, const std::string& command);
    ErrorCode code() const { return code_; }

  private:
    ErrorCode code_;
};

// No valid reply after every attempt: the board is off, not a marker board, or the line
// is too noisy.
class NoReply : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct DriverOptions {
    // How long to wait for a reply beyond the bytes' own time on a 2400 baud line.
    std::chrono::milliseconds replyTimeout{400};
    int attempts = 3;
};

class MarkerBoard {
  public:
    // Drives the board on `stream`, which it owns.
    explicit MarkerBoard(std::unique_ptr<serial::ByteStream> stream, DriverOptions options = {});
    // Drives the board on a stream owned by the caller (tests).
    explicit MarkerBoard(serial::ByteStream& stream, DriverOptions options = {});

    // Opens `path` at `baud` (2400 unless the board was changed), 8N1. OpenError.
    static std::unique_ptr<MarkerBoard> open(const std::string& path, int baud = kBaud,
                                             DriverOptions options = {});

    // "ROSA-MARKER 1": checks that a marker board answers.
    std::string identify();
    BoardState status();
    LedState turnOn(Led led);
    LedState turnOff(Led led);
    // std::invalid_argument (nothing sent) when `level` is outside 0..255.
    LedState setBrightness(Led led, int level);

    std::string description() const { return stream_.description(); }

  private:
    Reply transact(const Command& command);
    LedState ledCommand(const Command& command);

    std::unique_ptr<serial::ByteStream> owned_;
    serial::ByteStream& stream_;
    DriverOptions options_;
};

}  // namespace rosa::marker
