#pragma once
// Shared by rosad's tests: an in-process hub on 127.0.0.1:0 and a bounded wait.

#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "rosa/hub/client.h"
#include "rosa/hub/server.h"

namespace rosa::rosad::testing {

inline const std::string kSecret = "rosad-test-secret-0123456789";

inline std::unique_ptr<hub::Server> startHub(std::uint16_t port = 0) {
    hub::ServerOptions options;
    options.listen = {"127.0.0.1", port};
    options.secret = kSecret;
    auto server = std::make_unique<hub::Server>(options);
    server->start();
    return server;
}

inline std::unique_ptr<hub::Client> connectGround(std::uint16_t port, const std::string& name) {
    hub::ClientOptions options;
    options.hub = {"127.0.0.1", port};
    options.secret = kSecret;
    options.moduleName = name;
    options.backoffInitial = std::chrono::milliseconds(20);
    options.backoffMax = std::chrono::milliseconds(100);
    auto client = std::make_unique<hub::Client>(options);
    client->connect();
    return client;
}

// Waits for `condition`, checking it every few milliseconds, at most `timeout`.
inline bool waitFor(const std::function<bool()>& condition,
                    std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!condition()) {
        if (std::chrono::steady_clock::now() > deadline) {
            return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
}

}  // namespace rosa::rosad::testing
