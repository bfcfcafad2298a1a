#pragma once
// rosad's core, runnable in-process (the rosad program wraps one; tests run one on a
// thread): one hub connection, the modules it hosts, and one loop that dispatches each
// message to the module handling its major type, ticks every module every tick period,
// and tells every module when the hub link is lost and when it is back.

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rosa/core/clock.h"
#include "rosa/hub/client.h"
#include "rosa/rosad/config.h"
#include "rosa/rosad/module.h"

namespace rosa::rosad {

struct DaemonStats {
    std::uint64_t dispatched = 0;  // messages handed to a module
    std::uint64_t unhandled = 0;   // messages of a major type no module handles
    std::uint64_t ticks = 0;       // loop ticks
    std::uint64_t linkLosses = 0;  // times the hub link was lost
};

class Daemon {
  public:
    // `secret` is the deployment's hub secret (the secret file's content).
    Daemon(DaemonConfig config, std::string secret, Clock& clock = SteadyClock::instance());
    ~Daemon();
    Daemon(const Daemon&) = delete;
    Daemon& operator=(const Daemon&) = delete;

    // Before run(). std::invalid_argument when two modules claim the same major type.
    void addModule(std::unique_ptr<Module> module);

    // Connects to the hub (retrying every second while it cannot be reached), starts the
    // modules, and loops until requestStop(); then stops the modules (last started first)
    // and says goodbye to the hub. Throws hub::HubError for a refusal retrying cannot fix
    // (wrong secret, name taken) and a module's start error; started modules are stopped.
    void run();
    // Thread-safe and async-signal-safe: run() returns soon after.
    void requestStop();

    // True once every module started and the loop runs (tests wait on it).
    bool running() const { return running_.load(); }
    hub::LinkState linkState() const;
    DaemonStats stats() const;
    const DaemonConfig& config() const { return config_; }
    // The simulated world of --sim (its sources are set as the modules start): `rosa sim`
    // renders the lander cameras from it. Valid for the daemon's lifetime.
    SimulatedRover& simulatedRover() { return simulatedRover_; }

  private:
    bool connectUntilStopped();
    void startModules();
    void stopModules();
    void loop();
    void dispatch(const hub::Message& message);
    bool waitForStop(Duration timeout);

    DaemonConfig config_;
    SimulatedRover simulatedRover_;
    Clock& clock_;
    hub::ClientOptions clientOptions_;
    std::unique_ptr<hub::Client> client_;
    std::vector<std::unique_ptr<Module>> modules_;
    std::vector<Module*> started_;
    std::map<std::uint16_t, Module*> byMajor_;
    std::vector<ModuleContext> contexts_;
    int stopFd_ = -1;
    std::atomic<bool> running_{false};
    mutable std::mutex statsMutex_;
    DaemonStats stats_;
};

}  // namespace rosa::rosad
