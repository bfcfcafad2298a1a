#include "hub_commands.h"

namespace rosa::cli {

void registerHubCommands(CLI::App& app) {
    registerHubServerCommand(app);
    registerHubctlCommand(app);
}

}  // namespace rosa::cli
