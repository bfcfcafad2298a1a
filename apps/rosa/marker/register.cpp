// `rosa marker-sim` (the board simulator on a pty) and `rosa marker` (the board from the
// shell). Each `rosa marker` call opens the port afresh: the board's state lives in the
// board, never in this program.
#include <csignal>
#include <iostream>

#include <spdlog/spdlog.h>

#include "rosa/cli/command.h"
#include "rosa/core/log.h"
#include "rosa/marker/driver.h"
#include "rosa/marker/messages.h"
#include "rosa/marker/simulator.h"
#include "rosa/serial/faults.h"

namespace rosa::cli {
namespace {

using marker::LedState;
using rosa::Led;

std::string describe(Led led, const LedState& state) {
    return std::string(rosa::ledName(led)) + " LED " + (state.on ? "on" : "off") + ", brightness " +
           std::to_string(state.brightness);
}

Led ledArgument(const std::string& text) {
    try {
        return rosa::parseLedName(text);
    } catch (const std::invalid_argument& error) {
        throw UsageError(error.what());
    }
}

void registerSimulator(CLI::App& app) {
    auto* sim = app.add_subcommand(
        "marker-sim", "Simulate the marker board on a pseudo-terminal until SIGINT/SIGTERM");
    auto link = std::make_shared<std::string>();
    auto faults = std::make_shared<std::vector<std::string>>();
    auto scale = std::make_shared<double>(1.0);
    auto level = std::make_shared<std::string>("info");
    sim->add_option("--link", *link, "Symlink to create for the board's port (e.g. /tmp/marker)")
        ->required();
    sim->add_option("--fault", *faults,
                    "Wire faults: junk, slow=MS, split, drop=N (comma-separated or repeated)");
    sim->add_option("--time-scale", *scale, "Run the line's clock this many times faster")
        ->check(CLI::PositiveNumber);
    sim->add_option("--log-level", *level, "trace, debug, info, warn, error");
    setAction(sim, [=] {
        marker::SimulatorOptions options;
        std::string spec;
        try {
            for (const std::string& fault : *faults) {
                spec += (spec.empty() ? "" : ",") + fault;
            }
            options.faults = serial::parseFaults(spec);
            initLogging("marker-sim", *level);
        } catch (const std::invalid_argument& error) {
            throw UsageError(error.what());
        }
        // Signals go to sigwait() below, not to the simulator's thread.
        sigset_t signals;
        sigemptyset(&signals);
        sigaddset(&signals, SIGINT);
        sigaddset(&signals, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &signals, nullptr);

        ScaledClock clock(*scale);
        marker::PtyBoardSimulator simulator(*link, options, &clock);
        spdlog::info("marker board simulated on {} (pty {}), 2400 8N1, faults: {}", *link,
                     simulator.slavePath(), faults->empty() ? "none" : spec);
        std::cout << "marker-sim: board ready on " << *link << std::endl;
        marker::BoardState shown = simulator.state();
        const timespec pollEvery{0, 200'000'000};
        while (true) {
            const int signal = sigtimedwait(&signals, nullptr, &pollEvery);
            if (signal == SIGINT || signal == SIGTERM) {
                spdlog::info("marker board simulator stopping ({} commands answered)",
                             simulator.commandsAnswered());
                return 0;
            }
            const marker::BoardState now = simulator.state();
            for (Led led : rosa::kAllLeds) {
                if (now[led] != shown[led]) {
                    spdlog::info("{}", describe(led, now[led]));
                }
            }
            shown = now;
        }
    });
}

void registerClient(CLI::App& app) {
    auto* group = app.add_subcommand("marker", "Drive the marker board on a serial port");
    group->fallthrough();  // --port and --json may follow the subcommand
    group->require_subcommand(1);
    auto port = std::make_shared<std::string>();
    auto baud = std::make_shared<int>(marker::kBaud);
    auto timeoutMs = std::make_shared<int>(400);
    group->add_option("--port", *port, "The board's serial port (/dev/ttyUSB0, /tmp/marker)")
        ->required();
    group->add_option("--baud", *baud, "Line speed (the board runs at 2400)")
        ->check(CLI::PositiveNumber);
    group->add_option("--timeout", *timeoutMs, "Milliseconds to wait for a reply")
        ->check(CLI::PositiveNumber);
    bool* json = addJsonFlag(group);

    auto open = [=] {
        marker::DriverOptions options;
        options.replyTimeout = std::chrono::milliseconds(*timeoutMs);
        return marker::MarkerBoard::open(*port, *baud, options);
    };
    auto printLed = [=](Led led, const LedState& state) {
        if (*json) {
            printJson(
                {{"led", rosa::ledName(led)}, {"on", state.on}, {"brightness", state.brightness}});
        } else {
            std::cout << describe(led, state) << "\n";
        }
        return 0;
    };

    auto* status = group->add_subcommand("status", "Print every LED's state, read from the board");
    setAction(status, [=] {
        const marker::BoardState state = open()->status();
        if (*json) {
            printJson({{"port", *port}, {"leds", marker::ledsToJson(state)}});
        } else {
            for (Led led : rosa::kAllLeds) {
                std::cout << describe(led, state[led]) << "\n";
            }
        }
        return 0;
    });

    auto ledName = std::make_shared<std::string>();
    auto* on = group->add_subcommand("on", "Turn an LED on (at its remembered brightness)");
    on->add_option("LED", *ledName, "rear, middle or front")->required();
    setAction(on, [=] {
        const Led led = ledArgument(*ledName);
        return printLed(led, open()->turnOn(led));
    });
    auto* off = group->add_subcommand("off", "Turn an LED off (its brightness is remembered)");
    off->add_option("LED", *ledName, "rear, middle or front")->required();
    setAction(off, [=] {
        const Led led = ledArgument(*ledName);
        return printLed(led, open()->turnOff(led));
    });
    auto level = std::make_shared<int>(0);
    auto* brightness = group->add_subcommand(
        "brightness", "Set an LED's brightness, 0..255 (an LED that is off stays off)");
    brightness->add_option("LED", *ledName, "rear, middle or front")->required();
    brightness->add_option("LEVEL", *level, "0 (dark) to 255 (full)")->required();
    setAction(brightness, [=] {
        const Led led = ledArgument(*ledName);
        if (*level < marker::kMinBrightness || *level > marker::kMaxBrightness) {
            throw UsageError("brightness " + std::to_string(*level) + " is out of range 0..255");
        }
        return printLed(led, open()->setBrightness(led, *level));
    });
}

}  // namespace

void registerMarkerCommands(CLI::App& app) {
    registerSimulator(app);
    registerClient(app);
}

}  // namespace rosa::cli
