#pragma once
// The hub without sockets: handshakes, registration and ID reservations, routing, queue
// policy and limits, time-outs and counters, for connections the caller names by a
// handle. It reads no clock (every call takes the time) and touches no descriptor, so a
// test drives it with bytes and a ManualClock; rosa::hub::Server is a poll() loop around
// one (libs/hub/src/server.cpp). Not thread-safe: one caller at a time.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/hub/server.h"

namespace rosa::hub {

class RoutingCore {
  public:
    using Handle = int;  // the caller's name for a connection (the server uses its fd)
    struct Span {
        const std::uint8_t* data = nullptr;
        std::size_t size = 0;
    };

    RoutingCore(ServerOptions options, TimePoint startedAt);
    ~RoutingCore();
    RoutingCore(const RoutingCore&) = delete;
    RoutingCore& operator=(const RoutingCore&) = delete;

    // A new connection from `peer` ("host:port"). False: refused (connection cap, or the
    // address has used up its failed-handshake budget); the caller closes it.
    bool open(Handle handle, const std::string& peer, TimePoint t);
    // accept() failed with `error` (errno): counted and logged; returns when to try again.
    TimePoint acceptFailed(int error, TimePoint t);
    // Bytes read from the connection.
    void received(Handle handle, const std::uint8_t* data, std::size_t size, TimePoint t);
    // The connection ended or failed (end of stream, a read or write error).
    void failed(Handle handle, const std::string& reason);
    // Whether to read from it now: false while it is closing, or while its answers wait
    // unread (back-pressure).
    bool wantsInput(Handle handle) const;
    bool hasOutput(Handle handle) const;
    // The next bytes to write, in priority order (control, reliable, latest-only), at most
    // 64 frames and 256 KiB; `out` is replaced. Then written() with what was written.
    void pendingOutput(Handle handle, std::vector<Span>& out);
    void written(Handle handle, std::size_t bytes, TimePoint t);
    // Deadlines, heartbeats, rates, reservations, rate-limit refills, log summaries.
    void tick(TimePoint t);
    // Connections that are finished, forgotten by the core: the caller closes them.
    std::vector<Handle> takeClosed(TimePoint t);
    // The `rosa hubctl stats` document.
    nlohmann::json stats(TimePoint t) const;
    void setPort(std::uint16_t port);

  private:
    class Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rosa::hub
