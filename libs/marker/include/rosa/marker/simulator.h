#pragma once
// The marker board simulator: the board's model behind a byte stream (normally the
// master side of a pty), at the pace of a 2400 baud line, with the same wire faults as
// every simulator of the suite (rosa::serial::FaultPlan).

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "rosa/core/clock.h"
#include "rosa/marker/board.h"
#include "rosa/serial/byte_stream.h"
#include "rosa/serial/fault_stream.h"
#include "rosa/serial/faults.h"
#include "rosa/serial/pty.h"

namespace rosa::marker {

struct SimulatorOptions {
    serial::FaultPlan faults;
    // Spend each byte's time on the line (kByteTime) on the injected clock: the command's
    // bytes arriving and the reply's bytes leaving, before the reply is written.
    bool paceLine = true;
};

class BoardSimulator {
  public:
    // `line` and `clock` must outlive the simulator.
    BoardSimulator(serial::ByteStream& line, Clock& clock, SimulatorOptions options = {});

    // Waits at most `timeout` for bytes, answers every command they complete. Returns
    // the number of commands answered. LinkLostError from the stream propagates.
    int poll(std::chrono::milliseconds timeout);

    // Thread-safe snapshots, for tests and the simulator's log.
    BoardState state() const;
    std::uint64_t commandsAnswered() const { return answered_.load(); }

  private:
    serial::FaultStream line_;  // every reply goes out through the fault plan
    Clock& clock_;
    SimulatorOptions options_;
    LineAssembler assembler_{'\r', '\n', kMaxCommandLength};
    mutable std::mutex mutex_;
    BoardModel model_;
    std::atomic<std::uint64_t> answered_{0};
};

// A simulated board on its own pty, served by a thread: what `rosa marker-sim`, `rosad
// --sim` and the tests run. The driver opens devicePath().
class PtyBoardSimulator {
  public:
    explicit PtyBoardSimulator(std::optional<std::filesystem::path> link = std::nullopt,
                               SimulatorOptions options = {}, Clock* clock = nullptr);
    ~PtyBoardSimulator();  // stops the thread, closes the pty, removes the link
    PtyBoardSimulator(const PtyBoardSimulator&) = delete;
    PtyBoardSimulator& operator=(const PtyBoardSimulator&) = delete;

    std::string devicePath() const { return pty_.devicePath(); }
    const std::string& slavePath() const { return pty_.slavePath(); }
    BoardState state() const { return simulator_.state(); }
    std::uint64_t commandsAnswered() const { return simulator_.commandsAnswered(); }

  private:
    serial::PtyPair pty_;
    BoardSimulator simulator_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

}  // namespace rosa::marker
