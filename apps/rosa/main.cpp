// `rosa`: the suite's command line. `rosa --help` lists the subcommands.
#include "rosa/cli/command.h"
#include "rosa/core/log.h"

int main(int argc, char** argv) {
    // Logs go to stderr, so that stdout carries only the results (`--json`). Subcommands that
    // serve (the hub, the simulators) set their own level.
    rosa::initLogging("rosa", "warn");
    CLI::App app{"rosa: the ROSA ground-station suite from the shell", "rosa"};
    app.set_version_flag("--version", "rosa " ROSA_VERSION);
    rosa::cli::registerPtuCommands(app);
    rosa::cli::registerVisionCommands(app);
    rosa::cli::registerHubCommands(app);
    rosa::cli::registerMarkerCommands(app);
    rosa::cli::registerRoverCommands(app);
    rosa::cli::registerTrackingCommands(app);
    rosa::cli::registerCameraCommands(app);
    rosa::cli::registerCalibrateCommands(app);
    return rosa::cli::runApp(app, argc, argv);
}
