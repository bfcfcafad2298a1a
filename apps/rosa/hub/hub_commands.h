#pragma once

#include "rosa/cli/command.h"

namespace rosa::cli {

// `rosa hub --listen HOST:PORT --secret-file FILE [options]`
void registerHubServerCommand(CLI::App& app);
// `rosa hubctl --hub HOST:PORT --secret-file FILE [--name NAME] COMMAND [--json]`
void registerHubctlCommand(CLI::App& app);

}  // namespace rosa::cli
