#pragma once
// A minimal rover-daemon loop for the mobility module, for tests: an in-process hub, the
// module's own hub client, and either manual stepping on a ManualClock or a background
// thread on a real clock. (The suite's daemon, apps/rosad, runs the same calls.)

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"
#include "rosa/rosad_mobility/mobility_module.h"
#include "rosa/rosad_mobility/module_config.h"

namespace rosa::testing {

inline const std::string kTestSecret = "mobility-test-secret-0123456789";

class MobilityDaemon {
  public:
    MobilityDaemon(Clock& clock, const nlohmann::json& config, const std::string& name = "rosad",
                   rosad::SimulatedRover* world = nullptr)
        : clock_(clock), config_(config) {
        hub::ServerOptions so;
        so.secret = kTestSecret;
        server_ = std::make_unique<hub::Server>(so);
        server_->start();
        client_ = std::make_unique<hub::Client>(options(name));
        client_->connect();
        module_ = rosad_mobility::makeMobilityModule();
        context_ = std::make_unique<rosad::ModuleContext>(
            rosad::ModuleContext{*client_, clock_, config_, true, world});
        module_->start(*context_);
    }

    ~MobilityDaemon() {
        stopThread();
        module_->stop();
        client_->close();
        server_->stop();
    }

    hub::ClientOptions options(const std::string& name) const {
        hub::ClientOptions o;
        o.hub = {"127.0.0.1", server_->port()};
        o.secret = kTestSecret;
        o.moduleName = name;
        return o;
    }

    // Delivers what is waiting (waiting up to `wait` real time for the first message), then
    // ticks once at the clock's time.
    void step(Duration wait = Duration::zero()) {
        bool first = true;
        while (auto m = client_->receive({}, first ? wait : Duration::zero())) {
            first = false;
            for (auto major : module_->handledMajors())
                if (m->major == major)
                    module_->handle(*m);
        }
        module_->tick(clock_.now());
    }

    // Runs the loop on its own thread (for a real or scaled clock).
    void runThread() {
        running_ = true;
        thread_ = std::thread([this] {
            while (running_)
                step(std::chrono::milliseconds(10));
        });
    }
    void stopThread() {
        running_ = false;
        if (thread_.joinable())
            thread_.join();
    }

    rosad::Module& module() { return *module_; }
    hub::Server& server() { return *server_; }

  private:
    Clock& clock_;
    nlohmann::json config_;
    std::unique_ptr<hub::Server> server_;
    std::unique_ptr<hub::Client> client_;
    std::unique_ptr<rosad::Module> module_;
    std::unique_ptr<rosad::ModuleContext> context_;
    std::atomic<bool> running_{false};
    std::thread thread_;
};

}  // namespace rosa::testing
