#pragma once
// A pseudo-terminal pair for simulators and tests: the simulator serves the master side,
// and any driver opens the slave path (or a symlink to it) as if it were a serial port.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "rosa/serial/byte_stream.h"

namespace rosa::serial {

class PtyPair {
  public:
    // Opens a new pty (raw mode, no echo). If `link` is given, makes it a symlink to the
    // slave device; an existing regular file at `link` is never replaced (OpenError), an
    // existing symlink is (a simulator that was killed leaves one behind).
    explicit PtyPair(std::optional<std::filesystem::path> link = std::nullopt);
    ~PtyPair();  // closes the master and removes the symlink
    PtyPair(const PtyPair&) = delete;
    PtyPair& operator=(const PtyPair&) = delete;

    // "/dev/pts/N"
    const std::string& slavePath() const;
    // The symlink, or the slave path when there is none: what a driver should open.
    std::string devicePath() const;

    // The master side, for the simulator. A driver closing the slave does not end it:
    // reads time out until a driver opens the slave again.
    ByteStream& master();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rosa::serial
