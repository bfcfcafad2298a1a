// The rosad program: --help, a bad configuration, --sim against a hub, and a clean exit on
// SIGTERM and SIGINT.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "rosa/core/message_types.h"
#include "rosa/marker/messages.h"
#include "rosa/testing/paths.h"
#include "support.h"

namespace rosa::rosad {
namespace {

using namespace std::chrono_literals;
using testing::waitFor;

int runQuiet(const std::string& arguments) {
    const int status =
        std::system((std::string(ROSAD_PATH) + " " + arguments + " >/dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RosadProgram, HelpAndBadConfiguration) {
    EXPECT_EQ(runQuiet("--help"), 0);
    rosa::testing::TempDir dir;
    const auto config = dir.path() / "rosad.json";
    std::ofstream(config) << R"({"hub": "127.0.0.1:5600", "colour": "red"})";
    EXPECT_EQ(runQuiet("--config " + config.string()), 2);
    EXPECT_EQ(runQuiet("--config " + (dir.path() / "missing.json").string()), 2);
    EXPECT_EQ(runQuiet("--hub nohost --print-config"), 2);
    EXPECT_EQ(runQuiet("--print-config"), 0);
}

std::string output(const std::string& command) {
    std::string text;
    FILE* pipe = ::popen(command.c_str(), "r");
    char buffer[4096];
    while (pipe && std::fgets(buffer, sizeof buffer, pipe)) {
        text += buffer;
    }
    if (pipe) {
        ::pclose(pipe);
    }
    return text;
}

TEST(RosadProgram, ModulesAreSwitchedByNameAndAnUnknownNameIsAUsageError) {
    EXPECT_EQ(runQuiet("--enable camra --print-config"), 2);
    EXPECT_EQ(runQuiet("--disable mobilty --print-config"), 2);
    const std::string stderrText =
        output(std::string(ROSAD_PATH) + " --enable camra --print-config 2>&1");
    EXPECT_NE(stderrText.find("unknown module \"modules.camra\""), std::string::npos) << stderrText;
    const auto printed = nlohmann::json::parse(
        output(std::string(ROSAD_PATH) + " --disable camera --enable marker --print-config"));
    EXPECT_EQ(printed["modules"]["camera"]["enabled"], false);
    EXPECT_EQ(printed["modules"]["marker"]["enabled"], true);
    rosa::testing::TempDir dir;
    const auto config = dir.path() / "rosad.json";
    std::ofstream(config) << R"({"modules": {"markers": {}}})";
    EXPECT_EQ(runQuiet("--config " + config.string() + " --print-config"), 2);
}

// The rover PC is a 650 MHz Celeron: rosad maps no Qt at all, and OpenCV only when the
// camera module is built in.
TEST(RosadProgram, MapsNoQt) {
    const std::string libraries = output("ldd " + std::string(ROSAD_PATH));
    ASSERT_NE(libraries.find("libc.so"), std::string::npos) << libraries;
    EXPECT_EQ(libraries.find("libQt"), std::string::npos) << libraries;
    const std::string help = output(std::string(ROSAD_PATH) + " --help");
    const auto builtIn = help.find("built in: ");
    ASSERT_NE(builtIn, std::string::npos) << help;
    const std::string modules = help.substr(builtIn, help.find(')', builtIn) - builtIn);
    const bool cameraBuiltIn = modules.find("camera") != std::string::npos;
    EXPECT_EQ(libraries.find("libopencv") != std::string::npos, cameraBuiltIn) << libraries;
}

class RosadRunning : public ::testing::TestWithParam<int> {};

TEST_P(RosadRunning, SimServesTheBoardAndTheSignalStopsItCleanly) {
    auto server = testing::startHub();
    rosa::testing::TempDir dir;
    const auto secret = dir.path() / "hub.secret";
    std::ofstream(secret) << testing::kSecret << "\n";
    ::chmod(secret.c_str(), 0600);
    const std::string hub = "127.0.0.1:" + std::to_string(server->port());

    const pid_t pid = fork();
    if (pid == 0) {
        execl(ROSAD_PATH, ROSAD_PATH, "--hub", hub.c_str(), "--secret-file", secret.c_str(),
              "--sim", "--log-level", "warn", static_cast<char*>(nullptr));
        _exit(127);
    }
    auto ground = testing::connectGround(server->port(), "ground");
    // rosad is up when it answers a query through the hub.
    hub::Filter results;
    results.major = msg::MarkerState;
    results.minor = marker::kCommandResult;
    ASSERT_TRUE(waitFor(
        [&] {
            if (ground->send("rosad", msg::MarkerCommand, marker::kQueryBoard,
                             hub::Message::bytes("{}")) != hub::SendStatus::Queued) {
                return false;
            }
            const auto reply = ground->receive(results, 500ms);
            return reply && marker::parseBoardEvent(reply->minor, reply->payloadText()).ok;
        },
        10s));
    ASSERT_EQ(ground->send("rosad", msg::MarkerCommand, marker::kSetLed,
                           hub::Message::bytes(R"({"led": "front", "on": true})")),
              hub::SendStatus::Queued);
    const auto on = ground->receive(results, 3s);
    ASSERT_TRUE(on);
    EXPECT_TRUE(marker::parseBoardEvent(on->minor, on->payloadText()).leds[rosa::Led::Front].on);

    ASSERT_EQ(kill(pid, GetParam()), 0);
    int status = 0;
    ASSERT_TRUE(waitFor([&] { return waitpid(pid, &status, WNOHANG) == pid; }, 5s));
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    // It said goodbye: its name is free at once.
    EXPECT_TRUE(waitFor([&] {
        const auto modules = ground->listModules();
        return std::none_of(modules.begin(), modules.end(),
                            [](const hub::ModuleInfo& m) { return m.name == "rosad"; });
    }));
}

INSTANTIATE_TEST_SUITE_P(Signals, RosadRunning, ::testing::Values(SIGTERM, SIGINT));

}  // namespace
}  // namespace rosa::rosad
