#pragma once
// The hub itself, runnable in-process: `rosa-hub` (and its alias `rosa hub`) wraps one,
// and tests run one on 127.0.0.1:0 and ask for its port. One thread with poll() serves
// every connection; no client can block it (non-blocking sockets, bounded queues per
// receiver, deadlines). The loop only moves bytes: routing, queue policy, limits, IDs and
// time-outs are the socket-free RoutingCore's (routing_core.h), on ServerOptions::clock.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"

namespace rosa::hub {

struct ServerOptions {
    Endpoint listen{"127.0.0.1", 0};
    std::string secret;                                    // at least kMinSecretBytes
    Duration handshakeTimeout = std::chrono::seconds(3);   // connect -> registered, or dropped
    Duration peerTimeout = std::chrono::seconds(10);       // nothing heard from a peer: dropped
    Duration heartbeatInterval = std::chrono::seconds(2);  // the hub and clients send one when idle
    Duration writeTimeout = std::chrono::seconds(10);      // output waiting, none written: dropped
    std::size_t reliableQueueLimit = 256;                  // reliable messages waiting per receiver
    std::uint32_t maxPayloadBytes = 8u << 20;              // larger frames close the connection
    Duration reclaimWindow = std::chrono::seconds(60);  // a gone module's ID is kept for its token

    // Exhaustion limits (docs/threat-model.md). Bytes waiting for one receiver, over all
    // its queues: beyond it latest-only messages are dropped first, then reliable ones are
    // refused (QueueFull to the sender).
    std::size_t receiverByteLimit = 64u << 20;
    std::size_t maxConnections = 256;  // beyond it a new connection is closed at once
    // The whole hub's memory for frames (every queued frame, counted once however many
    // receivers share it, plus kFrameOverhead each) and for connections' unfinished input
    // (each decoder's buffer). Over it the hub sheds the largest consumer first: first its
    // queued latest-only frames, then the connection itself (its queues are emptied, it is
    // sent Error TooManyRequests and closed). Counted in `rosa hubctl stats` ("memory").
    std::size_t memoryBudget = 128u << 20;
    // A frame whose first byte has arrived must be whole within this, or the hub sends
    // Error BadRequest and closes the connection (a trickled 8 MiB frame holds no memory
    // for ever).
    Duration frameTimeout = std::chrono::seconds(10);
    // Pings one module may have forwarded to one target and not yet answered; beyond it
    // the hub answers the pinger itself with PingStatus::Busy.
    std::size_t pingsInFlightPerOrigin = 16;
    std::size_t pingsInFlightPerTarget = 512;
    // Failed handshakes (wrong secret) per address: a burst, then one per refill period;
    // an address over its budget has new connections closed before any handshake.
    std::size_t failedHandshakeBurst = 10;
    Duration failedHandshakeRefill = std::chrono::seconds(1);
    Duration acceptPause =
        std::chrono::milliseconds(200);  // accept() out of descriptors (EMFILE): try again after
    // Log lines per kind (refusals, connections, accept errors) per window; the rest are
    // counted and summed up in one line.
    std::size_t logBurst = 20;
    Duration logWindow = std::chrono::seconds(10);
    // The hub's time (deadlines, reclaim window, rate limits); nullptr: the steady clock.
    // Tests pass a ManualClock (it must outlive the server).
    const Clock* clock = nullptr;
};

constexpr std::size_t kMinSecretBytes = 16;
// The bounds validateOptions() holds every option to.
constexpr Duration kMaxOptionDuration = std::chrono::hours(24);
constexpr std::size_t kMaxConnectionsLimit = 1024;
constexpr std::uint32_t kMaxPayloadLimit = 64u << 20;
constexpr std::size_t kMaxReliableQueueLimit = 1u << 20;

// Throws std::invalid_argument naming the first option that would defeat its rule: a
// duration not in (0, kMaxOptionDuration] (or a heartbeat under 1 ms, or a peer time-out
// not longer than the heartbeat), a count of 0 or over its bound, a receiver limit that
// cannot hold one largest message or the largest module list, a memory budget under the
// receiver limit. Server and RoutingCore call it; `rosa-hub` checks its flags first.
void validateOptions(const ServerOptions& options);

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
