// The rosad program: --help, a bad configuration, --sim against a hub, and a clean exit on
// SIGTERM and SIGINT.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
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

// Issue 22: a module value that --print-config took and the start refused was exit 1;
// every section is checked by its module before either, so both exit 2 (docs/rosad.md).
TEST(RosadProgram, AModuleValueTheModuleRefusesIsAUsageErrorForPrintConfigAndStart) {
    rosa::testing::TempDir dir;
    const auto config = dir.path() / "rosad.json";
    const char* bad[] = {
        R"({"modules": {"mobility": {"watchdog_timeout_ms": 1e-300}}})",
        R"({"modules": {"mobility": {"watchdog_timeout_ms": 0}}})",
        R"({"modules": {"mobility": {"fix_sources": []}}})",
        R"({"modules": {"marker": {"baud": 1e9}}})",
        R"({"modules": {"marker": {"colour": "red"}}})",
        R"({"modules": {"camera": {"rate_hz": 1000}}})",
    };
    for (const char* text : bad) {
        std::ofstream(config) << text;
        EXPECT_EQ(runQuiet("--config " + config.string() + " --print-config"), 2) << text;
        // The start: it never gets to the secret file or the hub.
        EXPECT_EQ(runQuiet("--config " + config.string() + " --sim --secret-file /nonexistent"), 2)
            << text;
    }
    const std::string said =
        output(std::string(ROSAD_PATH) + " --config " + config.string() + " --print-config 2>&1");
    EXPECT_NE(said.find("modules.camera"), std::string::npos) << said;
    std::ofstream(config) << R"({"modules": {"mobility": {"watchdog_timeout_ms": 1e-300}}})";
    const std::string watchdog =
        output(std::string(ROSAD_PATH) + " --config " + config.string() + " --print-config 2>&1");
    EXPECT_NE(watchdog.find("watchdog_timeout_ms is 1e-300 ms (used as 0 ms)"), std::string::npos)
        << watchdog;
    std::ofstream(config) << R"({"modules": {"mobility": {"watchdog_timeout_ms": "off"}}})";
    EXPECT_EQ(runQuiet("--config " + config.string() + " --print-config"), 0);
}

// Issue 22: a symlink to /dev/zero grew rosad by about 1 GB/s and a FIFO blocked it
// forever; both are refused before a byte is read, as a usage error.
TEST(RosadProgram, AConfigurationThatIsADeviceOrAFifoIsRefusedAtOnce) {
    rosa::testing::TempDir dir;
    const auto zero = dir.path() / "zero.json";
    std::filesystem::create_symlink("/dev/zero", zero);
    const auto fifo = dir.path() / "fifo.json";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    for (const auto& path : {zero, fifo}) {
        const auto began = std::chrono::steady_clock::now();
        const std::string said = output("timeout 10 " + std::string(ROSAD_PATH) + " --config " +
                                        path.string() + " --print-config 2>&1; echo \"exit $?\"");
        EXPECT_LT(std::chrono::steady_clock::now() - began, 5s) << path;
        EXPECT_NE(said.find("not a regular file"), std::string::npos) << said;
        EXPECT_NE(said.find("exit 2"), std::string::npos) << said;
    }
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
