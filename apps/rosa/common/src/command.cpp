#include "rosa/cli/command.h"

#include <exception>
#include <iostream>
#include <memory>

namespace rosa::cli {
namespace {

// The action of the subcommand that was parsed last (the deepest one chosen).
Action& chosenAction() {
    static Action action;
    return action;
}

}  // namespace

void setAction(CLI::App* command, Action action) {
    auto shared = std::make_shared<Action>(std::move(action));
    command->callback([shared] { chosenAction() = *shared; });
}

bool* addJsonFlag(CLI::App* command) {
    auto flag = std::make_shared<bool>(false);
    command->add_flag("--json", *flag, "Print machine-readable JSON on stdout");
    // The App owns its options but not our bool: keep it alive as long as the process.
    static std::vector<std::shared_ptr<bool>> keep;
    keep.push_back(flag);
    return flag.get();
}

void printJson(const nlohmann::json& doc) {
    std::cout << doc.dump(2) << std::endl;
}

int runApp(CLI::App& app, int argc, char** argv) {
    app.require_subcommand(1);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << app.get_name() << ": " << e.what() << "\n"
                  << "Run with --help for usage.\n";
        return 2;
    }
    if (!chosenAction()) {
        std::cerr << app.get_name() << ": choose a subcommand (--help lists them)\n";
        return 2;
    }
    try {
        return chosenAction()();
    } catch (const UsageError& e) {
        std::cerr << app.get_name() << ": " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << app.get_name() << ": " << e.what() << "\n";
        return 1;
    }
}

}  // namespace rosa::cli
