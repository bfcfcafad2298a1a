#pragma once
#include "rosa/cli/command.h"

namespace rosa::cli {
void registerPtuSimCommand(CLI::App& app);
void registerPtuDriverCommands(CLI::App& app);
}  // namespace rosa::cli
