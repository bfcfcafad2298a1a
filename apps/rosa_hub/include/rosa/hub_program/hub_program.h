#pragma once
// The hub as a program: its command-line options and its run loop, shared by the
// stand-alone `rosa-hub` (what a lander runs: rosa::core and rosa::hub only, no Qt, no
// OpenCV) and by `rosa hub`, its alias in the suite's command line.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace rosa::hub_program {

struct HubArgs {
    std::string listen = "127.0.0.1:5600";
    std::string secretFile;
    std::size_t queueLimit = 256;
    std::uint32_t maxPayload = 8u << 20;
    double receiverLimitMiB = 64;
    std::size_t maxConnections = 256;
    double handshakeTimeout = 3;
    double peerTimeout = 10;
    double writeTimeout = 10;
    double heartbeat = 2;
    std::string logLevel = "info";
};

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
