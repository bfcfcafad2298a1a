#include "rosa/cli/command.h"

namespace rosa::cli {

// This group's subcommands are added here as their libraries land.
void registerRoverCommands(CLI::App& /*app*/) {}

}  // namespace rosa::cli
