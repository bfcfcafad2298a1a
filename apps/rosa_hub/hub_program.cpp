#include "rosa/hub_program/hub_program.h"

#include <pthread.h>
#include <signal.h>

#include <iostream>

#include "rosa/core/endpoint.h"
#include "rosa/core/log.h"
#include "rosa/hub/server.h"

namespace rosa::hub_program {

namespace {

bool isLoopback(const std::string& host) {
    return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace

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
                   "told 'queue full'")
        ->capture_default_str();
    cmd.add_option("--max-payload", args.maxPayload, "Largest message payload in bytes")
        ->capture_default_str();
    cmd.add_option("--receiver-limit", args.receiverLimitMiB,
                   "MiB waiting per receiver over all its queues: beyond it latest-only "
                   "messages are dropped, then senders are told 'queue full'")
        ->capture_default_str();
    cmd.add_option("--max-connections", args.maxConnections,
                   "Open connections beyond which a new one is closed at once")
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
    cmd.add_option("--heartbeat", args.heartbeat, "Seconds between heartbeats on idle links")
        ->capture_default_str();
    cmd.add_option("--log-level", args.logLevel, "trace, debug, info, warn, error or off")
        ->capture_default_str();
}

int runHub(const HubArgs& args, const std::string& program) {
    initLogging(program, args.logLevel);
    hub::ServerOptions options;
    try {
        options.listen = parseEndpoint(args.listen);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--listen: ") + e.what());
    }
    if (args.heartbeat <= 0 || args.peerTimeout <= args.heartbeat || args.handshakeTimeout <= 0 ||
        args.writeTimeout <= 0) {
        throw UsageError("timeouts must be positive and --peer-timeout longer than --heartbeat");
    }
    if (args.queueLimit == 0)
        throw UsageError("--queue-limit must be at least 1");
    // A receiver must hold at least one largest message.
    const double minLimitMiB = static_cast<double>(args.maxPayload) / (1u << 20) + 1;
    if (!(args.receiverLimitMiB >= minLimitMiB) || args.receiverLimitMiB > 1 << 20) {
        throw UsageError("--receiver-limit must be at least --max-payload + 1 MiB (" +
                         std::to_string(minLimitMiB) + ")");
    }
    if (args.maxConnections == 0)
        throw UsageError("--max-connections must be at least 1");
    options.secret = hub::readSecretFile(args.secretFile);
    options.reliableQueueLimit = args.queueLimit;
    options.maxPayloadBytes = args.maxPayload;
    options.receiverByteLimit = static_cast<std::size_t>(args.receiverLimitMiB * (1u << 20));
    options.maxConnections = args.maxConnections;
    options.handshakeTimeout = fromSeconds(args.handshakeTimeout);
    options.peerTimeout = fromSeconds(args.peerTimeout);
    options.writeTimeout = fromSeconds(args.writeTimeout);
    options.heartbeatInterval = fromSeconds(args.heartbeat);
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
