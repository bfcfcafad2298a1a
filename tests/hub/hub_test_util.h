#pragma once
// Helpers for the hub tests: a hub on 127.0.0.1:0 with short deadlines, clients for it,
// and waiting on a condition with a bounded deadline (never a bare sleep).

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "rosa/hub/client.h"
#include "rosa/hub/server.h"

namespace rosa::hub::testing {

using namespace std::chrono_literals;

inline const std::string kSecret = "test-secret-0123456789";

inline ServerOptions fastServerOptions() {
    ServerOptions o;
    o.listen = Endpoint{"127.0.0.1", 0};
    o.secret = kSecret;
    o.handshakeTimeout = 500ms;
    o.peerTimeout = 2s;
    o.heartbeatInterval = 200ms;
    o.writeTimeout = 2s;
    return o;
}

inline ClientOptions clientOptions(std::uint16_t port, const std::string& name,
                                   const std::string& secret = kSecret) {
    ClientOptions o;
    o.hub = Endpoint{"127.0.0.1", port};
    o.secret = secret;
    o.moduleName = name;
    o.connectTimeout = 2s;
    o.requestTimeout = 2s;
    o.backoffInitial = 20ms;
    o.backoffMax = 200ms;
    return o;
}

inline std::unique_ptr<Client> connectClient(std::uint16_t port, const std::string& name) {
    auto client = std::make_unique<Client>(clientOptions(port, name));
    client->connect();
    return client;
}

// Polls `condition` every few milliseconds until it holds or `timeout` passes.
inline bool eventually(const std::function<bool()>& condition, Duration timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (condition())
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return condition();
}

}  // namespace rosa::hub::testing
