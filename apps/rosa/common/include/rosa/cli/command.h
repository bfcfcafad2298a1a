#pragma once
// Conventions every `rosa` subcommand follows:
//  - exit status 0 on success, 1 on failure, 2 on a usage error; the reason on stderr;
//  - `--json` prints one machine-readable JSON document on stdout instead of text.
// A subcommand registers its options with CLI11 and its work with setAction().

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <stdexcept>
#include <string>

namespace rosa::cli {

// Returns the process's exit status.
using Action = std::function<int()>;

// Thrown by an action when the arguments parse but make no sense together: exit status 2.
class UsageError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Runs `action` when `command` is the subcommand chosen on the command line.
void setAction(CLI::App* command, Action action);

// Adds the `--json` flag to `command` and returns where its value lands.
bool* addJsonFlag(CLI::App* command);

// Prints `doc` on stdout, indented, with a newline.
void printJson(const nlohmann::json& doc);

// Parses argv against `app`, runs the chosen action, maps errors to exit statuses.
int runApp(CLI::App& app, int argc, char** argv);

// The register functions, one per folder of apps/rosa/.
void registerPtuCommands(CLI::App& app);
void registerVisionCommands(CLI::App& app);
void registerHubCommands(CLI::App& app);
void registerMarkerCommands(CLI::App& app);
void registerRoverCommands(CLI::App& app);
void registerTrackingCommands(CLI::App& app);
void registerCameraCommands(CLI::App& app);
void registerCalibrateCommands(CLI::App& app);

}  // namespace rosa::cli
