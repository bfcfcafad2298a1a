// `rosa-hub`: the hub a lander runs, on its own (docs/hub-protocol.md, "Operating it").
// The same options as `rosa hub`; exit 0 on SIGINT/SIGTERM, 1 on failure, 2 on bad usage.
#include <iostream>

#include "rosa/hub_program/hub_program.h"

int main(int argc, char** argv) {
    CLI::App app{
        "rosa-hub: the ROSA hub. Modules connect, authenticate with the deployment's "
        "secret, register a name, and exchange messages (docs/hub-protocol.md)"};
    rosa::hub_program::HubArgs args;
    rosa::hub_program::addHubOptions(app, args);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // A malformed or missing option is bad usage: exit 2, as `rosa hub` does.
        std::cerr << "rosa-hub: " << e.what() << "\nRun with --help for usage.\n";
        return 2;
    }
    try {
        return rosa::hub_program::runHub(args, "rosa-hub");
    } catch (const rosa::hub_program::UsageError& e) {
        std::cerr << "rosa-hub: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "rosa-hub: " << e.what() << "\n";
        return 1;
    }
}
