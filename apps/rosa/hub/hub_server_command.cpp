// `rosa hub`: the hub process. Runs until SIGINT or SIGTERM.
#include <signal.h>

#include <iostream>
#include <memory>

#include "hub_commands.h"
#include "rosa/core/log.h"
#include "rosa/hub/server.h"

namespace rosa::cli {

namespace {

struct HubArgs {
    std::string listen = "127.0.0.1:5600";
    std::string secretFile;
    std::size_t queueLimit = 256;
    std::uint32_t maxPayload = 8u << 20;
    double handshakeTimeout = 3;
    double peerTimeout = 10;
    double writeTimeout = 10;
    double heartbeat = 2;
    std::string logLevel = "info";
};

bool isLoopback(const std::string& host) {
    return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

int runHub(const HubArgs& args) {
    initLogging("rosa hub", args.logLevel);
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
    options.secret = hub::readSecretFile(args.secretFile);
    options.reliableQueueLimit = args.queueLimit;
    options.maxPayloadBytes = args.maxPayload;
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
    std::cout << "rosa hub: listening on " << options.listen.host << ":" << server.port()
              << std::endl;
    int signal = 0;
    sigwait(&signals, &signal);
    spdlog::info("hub: {} received, shutting down", signal == SIGTERM ? "SIGTERM" : "SIGINT");
    server.stop();
    return 0;
}

}  // namespace

void registerHubServerCommand(CLI::App& app) {
    auto args = std::make_shared<HubArgs>();
    CLI::App* cmd = app.add_subcommand(
        "hub",
        "Run the hub: modules connect, authenticate with the deployment's secret, "
        "register a name, and exchange messages (docs/hub-protocol.md)");
    cmd->add_option("--listen", args->listen,
                    "Address to listen on, HOST:PORT (port 0 picks a free one)")
        ->capture_default_str();
    cmd->add_option("--secret-file", args->secretFile,
                    "File holding the deployment's shared secret (>= 16 bytes, not readable "
                    "by others: chmod 600)")
        ->required();
    cmd->add_option("--queue-limit", args->queueLimit,
                    "Reliable messages (commands) waiting per receiver before senders are "
                    "told 'queue full'")
        ->capture_default_str();
    cmd->add_option("--max-payload", args->maxPayload, "Largest message payload in bytes")
        ->capture_default_str();
    cmd->add_option("--handshake-timeout", args->handshakeTimeout,
                    "Seconds a new connection has to authenticate and register")
        ->capture_default_str();
    cmd->add_option("--peer-timeout", args->peerTimeout,
                    "Seconds of silence after which a module is dropped")
        ->capture_default_str();
    cmd->add_option("--write-timeout", args->writeTimeout,
                    "Seconds a receiver may leave its data unread before it is dropped")
        ->capture_default_str();
    cmd->add_option("--heartbeat", args->heartbeat, "Seconds between heartbeats on idle links")
        ->capture_default_str();
    cmd->add_option("--log-level", args->logLevel, "trace, debug, info, warn, error or off")
        ->capture_default_str();
    setAction(cmd, [args] { return runHub(*args); });
}

}  // namespace rosa::cli
