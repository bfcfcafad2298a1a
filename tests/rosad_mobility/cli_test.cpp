// `rosa rover drive --wait` as an operator runs it (a separate process) against a real
// in-process hub and the mobility module on the real clock; then the hub goes away.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "module_harness.h"
#include "rosa/testing/paths.h"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

std::string readFile(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// `rosa ARGS...` with stdout and stderr into `output`.
pid_t spawnRosa(const std::vector<std::string>& args, const fs::path& output) {
    const pid_t pid = fork();
    if (pid == 0) {
        const int fd = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(ROSA_PROGRAM));
        for (const auto& a : args)
            argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(ROSA_PROGRAM, argv.data());
        _exit(127);
    }
    return pid;
}

// Waits (bounded) for the child to exit; its exit status, or -1 when it had to be killed.
int waitExit(pid_t pid, std::chrono::steady_clock::duration limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
        if (::waitpid(pid, &status, WNOHANG) == pid)
            return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        std::this_thread::sleep_for(10ms);
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1;
}

TEST(RoverCli, DriveWaitEndsWithAClearErrorSoonAfterTheHubDies) {
    rosa::testing::TempDir dir;
    const fs::path secret = dir.path() / "secret";
    std::ofstream(secret) << rosa::testing::kTestSecret;
    fs::permissions(secret, fs::perms::owner_read | fs::perms::owner_write);
    rosa::testing::MobilityDaemon daemon(rosa::SteadyClock::instance(), json::object());
    daemon.runThread();
    const std::string hub = "127.0.0.1:" + std::to_string(daemon.server().port());

    const fs::path output = dir.path() / "output";
    const pid_t pid = spawnRosa({"rover", "--hub", hub, "--secret-file", secret.string(), "drive",
                                 "straight", "--speed", "50", "--wait"},
                                output);
    // The rover moves (on the CLI's own keep-alives) ...
    rosa::hub::Client watcher(daemon.options("watcher"));
    watcher.connect();
    ASSERT_TRUE(watcher.subscribe({rosa::msg::MobilityStatus, std::nullopt, ""}));
    bool moving = false;
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (!moving && std::chrono::steady_clock::now() < until)
        if (auto m = watcher.receive({rosa::msg::MobilityStatus, std::nullopt, ""}, 100ms))
            moving = json::parse(m->payloadText()).value("state", "") == "moving";
    ASSERT_TRUE(moving) << readFile(output);
    // ... for a while, past the rover's 1 s watchdog.
    const auto later = std::chrono::steady_clock::now() + 1500ms;
    std::string state;
    while (std::chrono::steady_clock::now() < later)
        if (auto m = watcher.receive({rosa::msg::MobilityStatus, std::nullopt, ""}, 100ms))
            state = json::parse(m->payloadText()).value("state", "");
    EXPECT_EQ(state, "moving");
    watcher.close();

    // The hub dies: the CLI must not wait for a day.
    const auto died = std::chrono::steady_clock::now();
    daemon.server().stop();
    const int status = waitExit(pid, 15s);
    const auto took = std::chrono::steady_clock::now() - died;
    const std::string said = readFile(output);
    ASSERT_NE(status, -1) << "rosa rover drive --wait still waiting 15 s after the hub died";
    EXPECT_EQ(status, 1) << said;
    EXPECT_LT(took, 5s);
    EXPECT_NE(said.find("lost the link to the hub while waiting for the motion to end"),
              std::string::npos)
        << said;
}

}  // namespace
