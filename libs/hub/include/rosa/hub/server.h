#pragma once
// The hub itself, runnable in-process: `rosa hub` wraps one, and tests run one on
// 127.0.0.1:0 and ask for its port. One thread with poll() serves every connection; no
// client can block it (non-blocking sockets, bounded queues per receiver, deadlines).

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"

namespace rosa::hub {

using namespace std::chrono_literals;

struct ServerOptions {
    Endpoint listen{"127.0.0.1", 0};
    std::string secret;                        // at least kMinSecretBytes
    Duration handshakeTimeout = 3s;            // connect -> registered, or dropped
    Duration peerTimeout = 10s;                // nothing heard from a peer: dropped
    Duration heartbeatInterval = 2s;           // the hub and clients send one when idle
    Duration writeTimeout = 10s;               // output waiting, none written: dropped
    std::size_t reliableQueueLimit = 256;      // reliable messages waiting per receiver
    std::uint32_t maxPayloadBytes = 8u << 20;  // larger frames close the connection
    Duration reclaimWindow = 60s;              // a gone module's ID is kept for its token
};

constexpr std::size_t kMinSecretBytes = 16;

class Server {
  public:
    explicit Server(ServerOptions options);
    ~Server();  // stops
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    // Binds and listens (throws std::runtime_error naming the address on failure), then
    // serves on a background thread.
    void start();
    // Closes every connection and the listening socket; joins the thread. Idempotent.
    void stop();
    // The bound port (useful with port 0).
    std::uint16_t port() const;
    // The same document as `rosa hubctl stats`.
    nlohmann::json stats() const;

    class Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

// Reads a secret file for `rosa hub` / `rosa hubctl`: the whole file minus one trailing
// newline. Throws std::runtime_error with the reason if it is missing, shorter than
// kMinSecretBytes, or readable or writable by others (mode & 0007) or group-writable.
std::string readSecretFile(const std::string& path);

}  // namespace rosa::hub
