#include "rosa/hub_program/hub_program.h"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <iostream>

#include <spdlog/fmt/fmt.h>

#include "rosa/core/endpoint.h"
#include "rosa/core/log.h"
#include "rosa/hub/protocol.h"
#include "rosa/hub/server.h"

namespace rosa::hub_program {

namespace {

// A double as typed back to the user: 1e+308, 1e-300, nan (not 0.000000).
std::string shown(double value) {
    return fmt::format("{}", value);
}

bool isLoopback(const std::string& host) {
    return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

std::chrono::nanoseconds secondsOption(const std::string& flag, double seconds) {
    const std::string range = flag + " must be a number of seconds from 0.001 to 86400";
    // Before converting: 1e308 s (or nan, inf) does not fit in nanoseconds.
    if (!(seconds > 0) || !(seconds <= toSeconds(hub::kMaxOptionDuration)))
        throw UsageError(range + " (got " + shown(seconds) + ")");
    const Duration d = fromSeconds(seconds);
    // After: 1e-300 s is 0 ns, which would disable the rule.
    if (d < std::chrono::milliseconds(1) || d > hub::kMaxOptionDuration)
        throw UsageError(range + " (got " + shown(seconds) + ")");
    return d;
}

std::size_t mibOption(const std::string& flag, double mib, std::size_t minBytes,
                      std::size_t maxBytes) {
    const double mibBytes = 1024.0 * 1024.0;
    const std::string range = flag + " must be from " +
                              shown(static_cast<double>(minBytes) / mibBytes) + " to " +
                              shown(static_cast<double>(maxBytes) / mibBytes) + " MiB";
    if (!(mib > 0) || !(mib * mibBytes <= static_cast<double>(maxBytes)))
        throw UsageError(range + " (got " + shown(mib) + ")");
    const auto bytes = static_cast<std::size_t>(mib * mibBytes);
    if (bytes < minBytes || bytes > maxBytes)
        throw UsageError(range + " (got " + shown(mib) + ")");
    return bytes;
}

std::uint64_t countOption(const std::string& flag, const std::string& text, std::uint64_t min,
                          std::uint64_t max) {
    const std::string range =
        flag + " must be a whole number from " + std::to_string(min) + " to " + std::to_string(max);
    const bool digits = !text.empty() && text.size() <= 19 &&
                        text.find_first_not_of("0123456789") == std::string::npos;
    if (!digits)
        throw UsageError(range + " (got '" + text + "')");
    const std::uint64_t value = std::stoull(text);
    if (value < min || value > max)
        throw UsageError(range + " (got " + text + ")");
    return value;
}

void addHubOptions(CLI::App& cmd, HubArgs& args) {
    cmd.add_option("--listen", args.listen,
                   "Address to listen on, HOST:PORT (port 0 picks a free one)")
        ->capture_default_str();
    cmd.add_option("--secret-file", args.secretFile,
                   "File holding the deployment's shared secret (>= 16 bytes, not readable "
                   "by others: chmod 600)")
        ->required();
    cmd.add_option("--queue-limit", args.queueLimit,
                   "Reliable messages (commands) waiting per receiver before senders are "
                   "told 'queue full' (1..1048576)")
        ->capture_default_str();
    cmd.add_option("--max-payload", args.maxPayload,
                   "Largest message payload in bytes (1..67108864)")
        ->capture_default_str();
    cmd.add_option("--receiver-limit", args.receiverLimitMiB,
                   "MiB waiting per receiver over all its queues: beyond it latest-only "
                   "messages are dropped, then senders are told 'queue full'")
        ->capture_default_str();
    cmd.add_option("--memory-budget", args.memoryBudgetMiB,
                   "MiB the whole hub may hold in frames and unfinished input (at least "
                   "--receiver-limit): beyond it the largest consumer is shed first")
        ->capture_default_str();
    cmd.add_option("--max-connections", args.maxConnections,
                   "Open connections beyond which a new one is closed at once (1..1024)")
        ->capture_default_str();
    cmd.add_option("--handshake-timeout", args.handshakeTimeout,
                   "Seconds a new connection has to authenticate and register")
        ->capture_default_str();
    cmd.add_option("--peer-timeout", args.peerTimeout,
                   "Seconds of silence after which a module is dropped")
        ->capture_default_str();
    cmd.add_option("--write-timeout", args.writeTimeout,
                   "Seconds a receiver may leave its data unread before it is dropped")
        ->capture_default_str();
    cmd.add_option("--frame-timeout", args.frameTimeout,
                   "Seconds a frame may take from its first byte to its last")
        ->capture_default_str();
    cmd.add_option("--heartbeat", args.heartbeat, "Seconds between heartbeats on idle links")
        ->capture_default_str();
    cmd.add_option("--log-level", args.logLevel, "trace, debug, info, warn, error or off")
        ->capture_default_str();
}

int runHub(const HubArgs& args, const std::string& program) {
    try {
        initLogging(program, args.logLevel);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--log-level: ") + e.what());
    }
    hub::ServerOptions options;
    try {
        options.listen = parseEndpoint(args.listen);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--listen: ") + e.what());
    }
    // Every value is checked as the hub will use it (after conversion), before anything
    // starts: a value that passes here cannot defeat its rule later.
    options.handshakeTimeout = secondsOption("--handshake-timeout", args.handshakeTimeout);
    options.peerTimeout = secondsOption("--peer-timeout", args.peerTimeout);
    options.writeTimeout = secondsOption("--write-timeout", args.writeTimeout);
    options.frameTimeout = secondsOption("--frame-timeout", args.frameTimeout);
    options.heartbeatInterval = secondsOption("--heartbeat", args.heartbeat);
    if (options.peerTimeout <= options.heartbeatInterval)
        throw UsageError("--peer-timeout must be longer than --heartbeat");
    options.reliableQueueLimit = static_cast<std::size_t>(
        countOption("--queue-limit", args.queueLimit, 1, hub::kMaxReliableQueueLimit));
    options.maxPayloadBytes = static_cast<std::uint32_t>(
        countOption("--max-payload", args.maxPayload, 1, hub::kMaxPayloadLimit));
    options.maxConnections = static_cast<std::size_t>(
        countOption("--max-connections", args.maxConnections, 1, hub::kMaxConnectionsLimit));
    // A receiver must hold at least one largest message (and 1 MiB of others) and the
    // largest module list; the whole hub at least one receiver's limit.
    const std::size_t minReceiver =
        std::max<std::size_t>(std::size_t{options.maxPayloadBytes} + (1u << 20),
                              options.maxConnections * hub::wire::kMaxModuleListEntryBytes + 1024);
    constexpr std::size_t kMaxBytes = std::size_t{1} << 40;  // 1 TiB
    options.receiverByteLimit =
        mibOption("--receiver-limit", args.receiverLimitMiB, minReceiver, kMaxBytes);
    options.memoryBudget =
        mibOption("--memory-budget", args.memoryBudgetMiB, options.receiverByteLimit, kMaxBytes);
    options.secret = hub::readSecretFile(args.secretFile);
    try {
        hub::validateOptions(options);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    if (!isLoopback(options.listen.host)) {
        spdlog::warn(
            "hub: listening on {} beyond loopback: anyone who can reach it may try the "
            "secret; see docs/threat-model.md",
            options.listen.host);
    }

    // Signals are taken synchronously by this thread; the hub's thread inherits the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    hub::Server server(options);
    server.start();
    std::cout << program << ": listening on " << options.listen.host << ":" << server.port()
              << std::endl;
    int signal = 0;
    sigwait(&signals, &signal);
    spdlog::info("hub: {} received, shutting down", signal == SIGTERM ? "SIGTERM" : "SIGINT");
    server.stop();
    return 0;
}

}  // namespace rosa::hub_program
