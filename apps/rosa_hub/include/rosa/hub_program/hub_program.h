#pragma once
// The hub as a program: its command-line options and its run loop, shared by the
// stand-alone `rosa-hub` (what a lander runs: rosa::core and rosa::hub only, no Qt, no
// OpenCV) and by `rosa hub`, its alias in the suite's command line.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace rosa::hub_program {

// Counts are kept as typed and converted by runHub (CLI11 would take "-1" for an unsigned
// count as its largest value); every value is checked as the hub will use it.
struct HubArgs {
    std::string listen = "127.0.0.1:5600";
    std::string secretFile;
    std::string queueLimit = "256";
    std::string maxPayload = "8388608";
    double receiverLimitMiB = 64;
    double memoryBudgetMiB = 128;
    std::string maxConnections = "256";
    double handshakeTimeout = 3;
    double peerTimeout = 10;
    double writeTimeout = 10;
    double frameTimeout = 10;
    double heartbeat = 2;
    std::string logLevel = "info";
};

// Converts and checks one hub option as used, throwing UsageError naming the flag:
// seconds to a Duration (finite, at most 24 h before converting, at least 1 ms after),
// MiB to bytes (finite, the byte count within [minBytes, maxBytes]), a count (decimal
// digits only, within [min, max]).
std::chrono::nanoseconds secondsOption(const std::string& flag, double seconds);
std::size_t mibOption(const std::string& flag, double mib, std::size_t minBytes,
                      std::size_t maxBytes);
std::uint64_t countOption(const std::string& flag, const std::string& text, std::uint64_t min,
                          std::uint64_t max);

// A bad option value (exit 2); other failures throw std::runtime_error (exit 1).
class UsageError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// Adds the hub's options to `command`, writing into `args` (which must outlive parsing).
void addHubOptions(CLI::App& command, HubArgs& args);

// Runs the hub until SIGINT or SIGTERM; prints "<program>: listening on HOST:PORT" on
// stdout once it listens. Returns the exit status.
int runHub(const HubArgs& args, const std::string& program);

}  // namespace rosa::hub_program
