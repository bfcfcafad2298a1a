#include "ptu_commands.h"

namespace rosa::cli {

void registerPtuCommands(CLI::App& app) {
    registerPtuDriverCommands(app);
    registerPtuSimCommand(app);
}

}  // namespace rosa::cli
