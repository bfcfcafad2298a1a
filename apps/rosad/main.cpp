// rosad: the rover daemon. Reads its configuration, connects to the hub, hosts the
// rover's modules (marker board, mobility, camera: those built in and switched on by the
// configuration) until SIGTERM or SIGINT. docs/rosad.md.
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "rosa/core/log.h"
#include "rosa/hub/server.h"
#include "rosa/rosad/config.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad/module_registry.h"
#ifdef ROSAD_WITH_MARKER
#include "rosa/rosad_marker/marker_module.h"
#endif
#ifdef ROSAD_WITH_MOBILITY
#include "rosa/rosad_mobility/mobility_module.h"
#include "rosa/rosad_mobility/module_config.h"
#endif
#ifdef ROSAD_WITH_CAMERA
#include "rosa/rosad_camera/camera_module.h"
#endif

namespace {

constexpr const char* kDefaultConfig = "/etc/rosa/rosad.json";

// Module registration: every module rosad knows, built in (ROSAD_MODULES in
// CMakeLists.txt) or not; the configuration picks among them (docs/rosad.md).
rosa::rosad::ModuleRegistry moduleRegistry() {
    using rosa::rosad::DaemonConfig;
    rosa::rosad::ModuleRegistry registry;
#ifdef ROSAD_WITH_MARKER
    registry.add(
        "marker", [](const DaemonConfig&) { return rosa::rosad_marker::makeMarkerModule(); },
        rosa::rosad_marker::checkMarkerConfig);
#else
    registry.addNotBuilt("marker");
#endif
#ifdef ROSAD_WITH_MOBILITY
    registry.add(
        "mobility", [](const DaemonConfig&) { return rosa::rosad_mobility::makeMobilityModule(); },
        [](const nlohmann::json& section) { rosa::rosad_mobility::parseMobilityConfig(section); });
#else
    registry.addNotBuilt("mobility");
#endif
#ifdef ROSAD_WITH_CAMERA
    registry.add(
        "camera",
        [](const DaemonConfig& config) {
            // Its odometry comes from rosad's own MobilityStatus, on a second hub connection.
            return rosa::rosad_camera::makeCameraModule(
                {config.hub, rosa::hub::readSecretFile(config.secretFile), config.name, {}});
        },
        rosa::rosad_camera::checkCameraConfig);
#else
    registry.addNotBuilt("camera");
#endif
    return registry;
}

std::string joined(const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& name : names) {
        text += (text.empty() ? "" : ", ") + name;
    }
    return text.empty() ? "none" : text;
}

}  // namespace

int main(int argc, char** argv) {
    const rosa::rosad::ModuleRegistry registry = moduleRegistry();
    CLI::App app{
        "rosad: the ROSA rover daemon. Connects to the hub and hosts the rover's "
        "modules (built in: " +
            joined(registry.builtNames()) +
            "). Configuration: a JSON file "
            "(docs/rosad.md), overridden by the flags below. Stops cleanly on SIGTERM/SIGINT.",
        "rosad"};
    std::string configPath;
    std::string hub;
    std::string secretFile;
    std::string name;
    std::string logLevel;
    std::string markerPort;
    bool simulate = false;
    bool printConfig = false;
    std::vector<std::string> enable;
    std::vector<std::string> disable;
    app.add_option("--config", configPath,
                   std::string("Configuration file (default: ") + kDefaultConfig +
                       " when it exists, else built-in defaults)");
    app.add_option("--hub", hub, "The hub, HOST:PORT (default 127.0.0.1:5600)");
    app.add_option("--secret-file", secretFile,
                   "File holding the deployment's hub secret (mode 0600 or 0640)");
    app.add_option("--name", name, "rosad's module name on the hub (default rosad)");
    app.add_flag("--sim", simulate,
                 "Drive simulated hardware (the board simulator on a pty, simulated tracks, "
                 "the simulated camera view)");
    app.add_option("--marker-port", markerPort, "The marker board's serial port");
    app.add_option("--enable", enable,
                   "Switch a module on (repeatable): " + joined(registry.names()));
    app.add_option("--disable", disable, "Switch a module off (repeatable)");
    app.add_option("--log-level", logLevel, "trace, debug, info, warn, error");
    app.add_flag("--print-config", printConfig, "Print the effective configuration and exit");
    app.set_version_flag("--version", "rosad " ROSA_VERSION);
    CLI11_PARSE(app, argc, argv);

    rosa::rosad::DaemonConfig config;
    rosa::rosad::ModuleRegistry::Selection selection;
    try {
        if (!configPath.empty()) {
            config = rosa::rosad::loadConfig(configPath);
        } else if (std::filesystem::exists(kDefaultConfig)) {
            config = rosa::rosad::loadConfig(kDefaultConfig);
        }
        if (!hub.empty()) {
            config.hub = rosa::parseEndpoint(hub);
        }
        if (!secretFile.empty()) {
            config.secretFile = secretFile;
        }
        if (!name.empty()) {
            config.name = name;
        }
        if (!logLevel.empty()) {
            config.logLevel = logLevel;
        }
        if (!markerPort.empty()) {
            config.modules["marker"]["port"] = markerPort;
        }
        config.simulate = config.simulate || simulate;
        for (const std::string& module : enable) {
            rosa::rosad::setModuleEnabled(config, module, true);
        }
        for (const std::string& module : disable) {
            rosa::rosad::setModuleEnabled(config, module, false);
        }
        selection = registry.select(config);  // unknown or unbuilt modules: exit 2
        registry.check(config, selection);    // a section its module refuses: exit 2 too
        if (printConfig) {
            std::cout << rosa::rosad::configToJson(config).dump(2) << std::endl;
            return 0;
        }
        rosa::initLogging("rosad", config.logLevel);
    } catch (const std::exception& error) {
        std::cerr << "rosad: " << error.what() << "\n";
        return 2;
    }

    // SIGTERM and SIGINT are taken by one thread, which asks the daemon to stop; every
    // other thread (the hub client's, the modules') inherits the blocked mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    try {
        const std::string secret = rosa::hub::readSecretFile(config.secretFile);
        rosa::rosad::Daemon daemon(config, secret);
        registry.addTo(daemon);
        for (const std::string& module : selection.notBuilt) {
            spdlog::warn("module \"{}\" is not built into this rosad: not started", module);
        }
        if (selection.enabled.empty()) {
            spdlog::warn("no module enabled: rosad only holds its hub connection");
        }
        std::thread signalThread([&] {
            int signal = 0;
            sigwait(&signals, &signal);
            if (signal != 0) {
                spdlog::info("{} received", signal == SIGTERM ? "SIGTERM" : "SIGINT");
            }
            daemon.requestStop();
        });
        struct JoinSignalThread {
            std::thread& thread;
            ~JoinSignalThread() {
                // Wake sigwait() if run() ended on its own.
                pthread_kill(thread.native_handle(), SIGTERM);
                thread.join();
            }
        } join{signalThread};
        spdlog::info("rosad starting: hub {}, name \"{}\", modules {}{}", config.hub.toString(),
                     config.name, joined(selection.enabled),
                     config.simulate ? ", simulated hardware" : "");
        daemon.run();
        spdlog::info("rosad stopped");
        return 0;
    } catch (const std::exception& error) {
        spdlog::error("{}", error.what());
        return 1;
    }
}
