#pragma once
// A PTU-46 controller simulated at the wire: it serves the protocol of protocol.h on the
// master side of a pty, with the controller's echo, feedback modes, refusals, trapezoidal
// motion in (injected) real time, slaved mode, the reset sequence and asynchronous stop
// reports. docs/ptu-simulator.md lists what it models and what it does not.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "rosa/core/clock.h"
#include "rosa/serial/faults.h"

namespace rosa::ptu {

enum class Model { Ptu46_70, Ptu46_17_5 };
// "46-70" or "46-17.5"; throws std::invalid_argument naming the text otherwise.
Model parseModel(const std::string& text);
std::string modelName(Model model);

// The physical unit: gearing and where the hardware stops are, in positions.
struct UnitGeometry {
    double arcsecPerPosition = 0;
    long panStopMin = 0, panStopMax = 0;
    long tiltStopMin = 0, tiltStopMax = 0;
};
UnitGeometry geometryFor(Model model);

struct SimulatorConfig {
    Model model = Model::Ptu46_70;
    double resetSeconds = 20.0;  // the whole `R` sequence, in the clock's time
    serial::FaultPlan faults;
    unsigned seed = 46;  // the small unit-to-unit spread of the limits measured at reset
    // Where each axis physically points at encoder position 0, deg: 0 in the nominal world,
    // a field world's encoder zero offsets (docs/simulation.md). Only the physical angles
    // of SimulatorState show it; the wire reports positions, as the real unit does.
    double panZeroDeg = 0, tiltZeroDeg = 0;
};

// What the simulated controller is doing, for tests and `rosa ptu-sim`.
struct SimulatorState {
    long panPosition = 0, tiltPosition = 0;
    // The angles the axes physically point at: position times the resolution plus the
    // encoder zero (what a camera on the head sees; the simulated world's truth).
    double panDeg = 0, tiltDeg = 0;
    long panTarget = 0, tiltTarget = 0;
    long panMin = 0, panMax = 0, tiltMin = 0, tiltMax = 0;
    long panSpeed = 0, tiltSpeed = 0;
    bool moving = false;
    bool resetting = false;
    bool echo = true;
    bool verbose = true;
    bool limitsEnabled = true;
    bool slaved = false;
    bool velocityMode = false;  // CV: pure velocity speed control
    long commandsServed = 0;
    long resets = 0;
};

class Simulator {
  public:
    // Creates the pty (and `link`, a symlink to it) and serves it on a thread of its own.
    // `clock` must outlive this. Throws serial::OpenError if the pty or link cannot be made.
    Simulator(SimulatorConfig config, Clock& clock,
              std::optional<std::filesystem::path> link = std::nullopt);
    ~Simulator();  // stops serving, closes the pty, removes the link
    Simulator(const Simulator&) = delete;
    Simulator& operator=(const Simulator&) = delete;

    // What a driver opens: the link, or the pty slave.
    std::string devicePath() const;
    SimulatorState state() const;
    const SimulatorConfig& config() const;

    // Sends asynchronous tokens now (e.g. "!P"), as when an axis touches a stop.
    void injectAsync(const std::string& tokens);

    // Called (on the serving thread) with a line for each command served and each motion
    // that ended, for `rosa ptu-sim --print-state`.
    void setEventSink(std::function<void(const std::string&)> sink);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rosa::ptu
