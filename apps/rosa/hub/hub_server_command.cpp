// `rosa hub`: the hub process, an alias of the stand-alone `rosa-hub` (apps/rosa_hub),
// whose options and run loop it shares. Runs until SIGINT or SIGTERM.
#include <memory>

#include "hub_commands.h"
#include "rosa/hub_program/hub_program.h"

namespace rosa::cli {

void registerHubServerCommand(CLI::App& app) {
    auto args = std::make_shared<hub_program::HubArgs>();
    CLI::App* cmd = app.add_subcommand(
        "hub",
        "Run the hub (the same as the rosa-hub program): modules connect, authenticate "
        "with the deployment's secret, register a name, and exchange messages "
        "(docs/hub-protocol.md)");
    hub_program::addHubOptions(*cmd, *args);
    setAction(cmd, [args] {
        try {
            return hub_program::runHub(*args, "rosa hub");
        } catch (const hub_program::UsageError& e) {
            throw UsageError(e.what());
        }
    });
}

}  // namespace rosa::cli
