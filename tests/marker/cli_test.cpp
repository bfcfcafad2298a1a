// `rosa marker-sim` and `rosa marker` as an operator runs them: separate processes, a real
// pty between them, each `rosa marker` call opening the port afresh.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "rosa/testing/paths.h"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string rosa() {
    return ROSA_CLI_PATH;
}

struct CommandRun {
    int status = -1;
    std::string out;
};

CommandRun run(const std::string& arguments) {
    CommandRun result;
    FILE* pipe = popen((rosa() + " " + arguments + " 2>&1").c_str(), "r");
    char buffer[512];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) {
        result.out.append(buffer, n);
    }
    const int status = pclose(pipe);
    result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

class Simulator {
  public:
    Simulator(const fs::path& link, const std::string& fault) {
        pid_ = fork();
        if (pid_ == 0) {
            const std::string program = rosa();
            const std::string linkText = link.string();
            execl(program.c_str(), program.c_str(), "marker-sim", "--link", linkText.c_str(),
                  "--fault", fault.c_str(), "--log-level", "warn", static_cast<char*>(nullptr));
            _exit(127);
        }
        // Ready when its link exists (bounded wait on a condition).
        const auto deadline = std::chrono::steady_clock::now() + 5s;
        while (!fs::exists(link) && std::chrono::steady_clock::now() < deadline) {
            std::this_thread::sleep_for(5ms);
        }
    }
    int stop() {
        kill(pid_, SIGTERM);
        int status = 0;
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    ~Simulator() {
        if (pid_ > 0) {
            stop();
        }
    }

  private:
    pid_t pid_ = -1;
};

TEST(MarkerCli, TheBoardKeepsItsStateBetweenCalls) {
    rosa::testing::TempDir dir;
    const fs::path link = dir.path() / "marker";
    Simulator simulator(link, "junk");
    ASSERT_TRUE(fs::exists(link));
    const std::string port = "--port " + link.string();

    EXPECT_EQ(run("marker " + port + " brightness middle 77").status, 0);
    const CommandRun on = run("marker " + port + " on middle --json");
    ASSERT_EQ(on.status, 0) << on.out;
    EXPECT_EQ(nlohmann::json::parse(on.out)["brightness"], 77);
    EXPECT_EQ(run("marker " + port + " brightness front 9").status, 0);

    const CommandRun status = run("marker status --json " + port);
    ASSERT_EQ(status.status, 0) << status.out;
    const auto leds = nlohmann::json::parse(status.out)["leds"];
    EXPECT_EQ(leds["middle"]["on"], true);
    EXPECT_EQ(leds["middle"]["brightness"], 77);
    EXPECT_EQ(leds["front"]["on"], false);  // a brightness never turns an LED on
    EXPECT_EQ(leds["front"]["brightness"], 9);
    EXPECT_EQ(leds["rear"]["on"], false);
    EXPECT_EQ(leds["rear"]["brightness"], 0);

    const CommandRun text = run("marker " + port + " status");
    EXPECT_NE(text.out.find("middle LED on, brightness 77"), std::string::npos) << text.out;

    EXPECT_EQ(simulator.stop(), 0);
    EXPECT_FALSE(fs::exists(fs::symlink_status(link))) << "the simulator removes its link";
}

TEST(MarkerCli, BadArgumentsAreUsageErrorsAndNothingIsSent) {
    rosa::testing::TempDir dir;
    const fs::path link = dir.path() / "marker";
    Simulator simulator(link, "");
    const std::string port = "--port " + link.string();
    const CommandRun led = run("marker " + port + " on left");
    EXPECT_EQ(led.status, 2);
    EXPECT_NE(led.out.find("unknown LED \"left\""), std::string::npos) << led.out;
    const CommandRun level = run("marker " + port + " brightness rear 256");
    EXPECT_EQ(level.status, 2);
    EXPECT_NE(level.out.find("256"), std::string::npos) << level.out;
    EXPECT_EQ(run("marker " + port + " frobnicate").status, 2);
    const CommandRun status = run("marker " + port + " status --json");
    ASSERT_EQ(status.status, 0);
    EXPECT_EQ(nlohmann::json::parse(status.out)["leds"]["rear"]["brightness"], 0);
}

TEST(MarkerCli, AMissingPortFailsNamingThePath) {
    rosa::testing::TempDir dir;
    const CommandRun result = run("marker --port " + (dir.path() / "nothing").string() + " status");
    EXPECT_EQ(result.status, 1);
    EXPECT_NE(result.out.find("nothing"), std::string::npos) << result.out;
}

TEST(MarkerCli, AnUnknownFaultIsAUsageError) {
    const CommandRun result = run("marker-sim --link /tmp/unused-marker-link --fault sparks");
    EXPECT_EQ(result.status, 2);
    EXPECT_NE(result.out.find("sparks"), std::string::npos) << result.out;
}

}  // namespace
