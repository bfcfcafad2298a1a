#pragma once
// A module of rosad, the rover daemon: it owns one piece of the rover's hardware (marker
// board, track drives, camera), takes its commands from hub messages and publishes its
// state. rosad owns the hub connection and the loop; modules never block in it.

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

#include "rosa/core/clock.h"
#include "rosa/hub/client.h"
#include "rosa/rosad/simulated_rover.h"

namespace rosa::rosad {

struct ModuleContext {
    hub::Client& hub;              // connected and registered; modules send and publish on it
    Clock& clock;                  // injected time
    const nlohmann::json& config;  // this module's section of the daemon's configuration
    bool simulate;                 // --sim: use the simulated hardware
    // With --sim: the world the simulated modules share (null otherwise). A simulated
    // module registers what it knows of the truth here and may read the others'.
    SimulatedRover* simulatedRover = nullptr;
};

class Module {
  public:
    virtual ~Module() = default;
    // "marker", "mobility", "camera": the config section and the log prefix.
    virtual std::string name() const = 0;
    // The message major types this module handles (rosa/core/message_types.h).
    virtual std::vector<std::uint16_t> handledMajors() const = 0;
    // Opens the hardware, subscribes, declares services. Throws with a clear reason.
    virtual void start(ModuleContext& context) = 0;
    // One message of a handled major type. Must return quickly.
    virtual void handle(const hub::Message& message) = 0;
    // Called at least every 20 ms: publish status, run watchdogs, advance motion.
    virtual void tick(TimePoint now) = 0;
    // Puts the hardware in its safe state (tracks stopped) and releases it.
    virtual void stop() = 0;
    // Called when the hub link is lost (true) or back (false): a lost link stops the rover.
    virtual void linkChanged(bool lost) { (void)lost; }
    // The services this module offers and takes (rosad declares them all on the hub, so
    // ground modules can discover the rover's). Asked once, after start().
    virtual std::vector<hub::Service> services() const { return {}; }
};

}  // namespace rosa::rosad
