// `rosa ptu-sim`: the PTU-46 simulator on a pty, until SIGINT or SIGTERM.

#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <mutex>

#include "ptu_commands.h"
#include "rosa/core/clock.h"
#include "rosa/ptu/simulator.h"

namespace rosa::cli {

namespace {

struct SimOptions {
    std::string link;
    std::string model = "46-70";
    double timeScale = 1.0;
    double resetSeconds = 20.0;
    std::vector<std::string> faults;
    bool printState = false;
    unsigned seed = 46;
};

nlohmann::json stateJson(const ptu::SimulatorState& s) {
    return {{"pan_position", s.panPosition},
            {"tilt_position", s.tiltPosition},
            {"pan_target", s.panTarget},
            {"tilt_target", s.tiltTarget},
            {"moving", s.moving},
            {"resetting", s.resetting},
            {"echo", s.echo},
            {"verbose", s.verbose},
            {"soft_limits", s.limitsEnabled},
            {"slaved", s.slaved},
            {"commands_served", s.commandsServed},
            {"pan_limits", {s.panMin, s.panMax}},
            {"tilt_limits", {s.tiltMin, s.tiltMax}}};
}

int runSimulator(const SimOptions& o, bool json) {
    // Written so that NaN fails too; bounded so that clock arithmetic cannot overflow.
    if (!(o.timeScale >= 0.01 && o.timeScale <= 1000))
        throw UsageError("--time-scale must be 0.01 to 1000");
    if (!(o.resetSeconds >= 0 && o.resetSeconds <= 600))
        throw UsageError("--reset-seconds must be 0 to 600");
    ptu::SimulatorConfig config;
    try {
        config.model = ptu::parseModel(o.model);
        std::string spec;
        for (const auto& f : o.faults)
            spec += f + ",";
        config.faults = serial::parseFaults(spec);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    config.resetSeconds = o.resetSeconds;
    config.seed = o.seed;

    // Signals are taken by sigwait below, not by a handler: block them before any thread starts.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    ScaledClock clock(o.timeScale);
    ptu::Simulator sim(config, clock, std::filesystem::path(o.link));
    std::mutex outputMutex;
    if (o.printState) {
        sim.setEventSink([&](const std::string& line) {
            std::lock_guard lock(outputMutex);
            if (json) {
                std::cout << nlohmann::json{{"event", line}}.dump() << std::endl;
            } else {
                std::cout << "ptu-sim: " << line << std::endl;
            }
        });
    }
    {
        std::lock_guard lock(outputMutex);
        const auto s = sim.state();
        if (json) {
            std::cout << nlohmann::json{{"link", sim.devicePath()},
                                        {"model", ptu::modelName(config.model)},
                                        {"time_scale", o.timeScale},
                                        {"state", stateJson(s)}}
                             .dump()
                      << std::endl;
        } else {
            std::cout << "ptu-sim: PTU-" << ptu::modelName(config.model) << " simulator serving "
                      << sim.devicePath() << " (time scale " << o.timeScale << ", reset "
                      << o.resetSeconds << " s; limits pan " << s.panMin << ".." << s.panMax
                      << ", tilt " << s.tiltMin << ".." << s.tiltMax
                      << " positions); stop with Ctrl-C" << std::endl;
        }
    }
    const timespec tick{1, 0};
    long lastServed = -1;
    bool lastMoving = false;
    for (;;) {
        const int sig = sigtimedwait(&signals, nullptr, &tick);
        if (sig > 0) {
            std::lock_guard lock(outputMutex);
            if (!json)
                std::cout << "ptu-sim: stopping (signal " << sig << "), removing " << o.link
                          << std::endl;
            break;
        }
        if (o.printState) {
            const auto s = sim.state();
            if (s.commandsServed != lastServed || s.moving || lastMoving) {
                std::lock_guard lock(outputMutex);
                if (json) {
                    std::cout << nlohmann::json{{"state", stateJson(s)}}.dump() << std::endl;
                } else {
                    std::cout << "ptu-sim: pan " << s.panPosition << " -> " << s.panTarget
                              << ", tilt " << s.tiltPosition << " -> " << s.tiltTarget
                              << " positions"
                              << (s.resetting ? ", resetting"
                                  : s.moving  ? ", moving"
                                              : ", idle")
                              << ", echo " << (s.echo ? "on" : "off") << ", "
                              << (s.verbose ? "verbose" : "terse") << ", " << s.commandsServed
                              << " commands" << std::endl;
                }
            }
            lastServed = s.commandsServed;
            lastMoving = s.moving;
        }
    }
    return 0;  // the simulator's destructor closes the pty and removes the link
}

}  // namespace

void registerPtuSimCommand(CLI::App& app) {
    auto options = std::make_shared<SimOptions>();
    CLI::App* cmd =
        app.add_subcommand("ptu-sim", "Simulate a PTU-46 controller on a pseudo-terminal");
    cmd->add_option("--link", options->link, "Make PATH a symlink to the simulator's pty")
        ->required();
    cmd->add_option("--model", options->model, "PTU model: 46-70 or 46-17.5")
        ->capture_default_str();
    cmd->add_option("--time-scale", options->timeScale,
                    "Run the controller's clock this many times faster")
        ->capture_default_str();
    cmd->add_option("--reset-seconds", options->resetSeconds,
                    "Duration of the reset sequence (controller time)")
        ->capture_default_str();
    cmd->add_option("--fault", options->faults,
                    "Inject faults: junk, slow=MS, split, drop=N (comma-separated or repeated)");
    cmd->add_option("--seed", options->seed,
                    "Seed of the unit-to-unit spread of the measured limits")
        ->capture_default_str();
    cmd->add_flag("--print-state", options->printState,
                  "Print each command served and the state every second");
    bool* json = addJsonFlag(cmd);
    setAction(cmd, [options, json] { return runSimulator(*options, *json); });
}

}  // namespace rosa::cli
