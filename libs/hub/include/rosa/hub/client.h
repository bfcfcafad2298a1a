#pragma once
// The hub client library (no Qt). A Client connects to `rosa hub`, proves it knows the
// deployment's secret, registers a unique module name and gets an ID. One background
// thread owns the socket: it answers the hub's heartbeats and pings, fills the inbox, and
// when the link drops it reconnects with exponential back-off and jitter, reclaims the
// same ID with the token the hub issued, and replays the subscriptions and services.
// All member functions are thread-safe.
//
// Waiting on it from a loop: poll `eventFd()` for POLLIN (it is readable when messages
// are waiting or the link state changed), call `clearEvents()`, then drain with
// `tryReceive()` and look at `linkState()`. rosa::hub_qt::QtClient does this in a Qt
// event loop.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"
#include "rosa/hub/message.h"
#include "rosa/hub/types.h"

namespace rosa::hub {

// Connect / register failures that retrying will not fix on its own (wrong secret, name
// held by a live module, protocol mismatch), or a hub that cannot be reached in time.
class HubError : public std::runtime_error {
  public:
    enum class Kind { Unreachable, AuthRefused, NameTaken, Protocol, Closed, Timeout };
    HubError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
    Kind kind() const { return kind_; }

  private:
    Kind kind_;
};

struct ClientOptions {
    Endpoint hub{"127.0.0.1", 5600};
    std::string secret;      // the deployment's shared secret (bytes)
    std::string moduleName;  // unique among live modules: [A-Za-z0-9_.-], 1..64 chars
    Duration connectTimeout = std::chrono::seconds(3);  // connect + handshake + registration
    Duration requestTimeout =
        std::chrono::seconds(2);  // a request's answer from the hub (send ack, list, ...)
    bool autoReconnect = true;
    Duration backoffInitial =
        std::chrono::milliseconds(100);             // doubled after each failed attempt ...
    Duration backoffMax = std::chrono::seconds(3);  // ... up to this, each with +-25 % jitter
    std::size_t inboxCapacity = 4096;  // beyond it the oldest message is dropped (counted)
};

// Which messages a subscription or a receive() lets through. Empty fields match all.
struct Filter {
    std::optional<std::uint16_t> major;
    std::optional<std::uint16_t> minor;
    std::string sender;  // module name
    bool matches(const Message& message) const;
};

enum class LinkState : std::uint8_t {
    Disconnected = 0,  // before connect() or after close()
    Connected = 1,     // authenticated and registered
    Reconnecting = 2,  // link lost; retrying with back-off
};
const char* toString(LinkState state);

struct ClientStats {
    std::uint64_t received = 0;
    std::uint64_t sent = 0;
    std::uint64_t inboxDrops = 0;  // messages dropped because the inbox was full
    std::uint64_t reconnects = 0;
};

class Client {
  public:
    explicit Client(ClientOptions options);
    ~Client();  // closes
    Client(const Client&) = delete;
    Client& operator=(const Client&) = delete;

    // Connects, authenticates and registers; blocks up to connectTimeout. Throws HubError.
    // After it returns, lost links are re-established in the background (autoReconnect).
    void connect();
    // Says goodbye to the hub and stops the background thread. Idempotent.
    void close();

    LinkState linkState() const;
    bool connected() const { return linkState() == LinkState::Connected; }
    ModuleId id() const;
    const std::string& name() const { return options_.moduleName; }
    // The reconnect token the hub issued at registration (hex), or empty.
    std::string reconnectToken() const;

    // Unicast; blocks until the hub acknowledges (up to requestTimeout).
    SendStatus send(const std::string& targetName, std::uint16_t major, std::uint16_t minor,
                    std::vector<std::uint8_t> payload, Delivery delivery = Delivery::Reliable);
    SendStatus send(ModuleId targetId, std::uint16_t major, std::uint16_t minor,
                    std::vector<std::uint8_t> payload, Delivery delivery = Delivery::Reliable);
    // To the subscribers of `major` (fire and forget). False when not connected.
    bool publish(std::uint16_t major, std::uint16_t minor, std::vector<std::uint8_t> payload,
                 Delivery delivery = Delivery::LatestOnly);
    // To every other registered module (fire and forget). False when not connected.
    bool broadcast(std::uint16_t major, std::uint16_t minor, std::vector<std::uint8_t> payload,
                   Delivery delivery = Delivery::Reliable);

    // Remembered and replayed after a reconnect. Blocks until the hub confirms (true) or
    // requestTimeout (false; still remembered).
    bool subscribe(const Subscription& subscription);
    bool unsubscribe(const Subscription& subscription);
    std::vector<Subscription> subscriptions() const;

    // Replaces this module's declared services (replayed after a reconnect).
    bool declareServices(std::vector<Service> services);
    // Every registered module with its services. Throws HubError when not connected or on
    // time-out.
    std::vector<ModuleInfo> listModules();
    // The modules that declared a service with this major type and role.
    std::vector<ModuleInfo> discover(std::uint16_t major,
                                     Service::Role role = Service::Role::Provides);
    // The hub's counters and queues (the document `rosa hubctl stats` prints).
    nlohmann::json hubStats();

    // Round-trip time to a module (by name) through the hub, or to the hub itself when
    // `target` is empty. Empty optional if the target is unknown or does not answer.
    std::optional<Duration> ping(const std::string& target,
                                 Duration timeout = std::chrono::seconds(1));

    // The oldest waiting message that matches `filter`, waiting up to `timeout` for one.
    // Messages that don't match stay in the inbox.
    std::optional<Message> receive(const Filter& filter = {}, Duration timeout = Duration::zero());
    std::optional<Message> tryReceive(const Filter& filter = {}) {
        return receive(filter, Duration::zero());
    }
    std::size_t pending() const;

    // Readable (POLLIN) while there are events; clearEvents() resets it before draining.
    int eventFd() const;
    void clearEvents();
    // Called on the background thread on every link state change (also the final
    // Disconnected in close()); keep it short, and valid until close() returned.
    void setLinkStateCallback(std::function<void(LinkState)> callback);

    ClientStats stats() const;

    class Impl;

  private:
    ClientOptions options_;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rosa::hub
