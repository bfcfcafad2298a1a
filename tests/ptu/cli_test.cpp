// `rosa ptu-sim` and `rosa ptu` as an operator runs them: real processes, a real pty.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "rosa/testing/paths.h"
#include "sim_helpers.h"

extern char** environ;

namespace rosa::ptu {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// The build tree: ROSA_BINARY_DIR, or (if ctest did not pass it) three levels above this
// test program, which lives in <build>/tests/ptu/.
fs::path buildDir() {
    try {
        return rosa::testing::binaryDir();
    } catch (const std::exception&) {
        return fs::read_symlink("/proc/self/exe").parent_path().parent_path().parent_path();
    }
}

std::string rosaProgram() {
    return (buildDir() / "apps/rosa/rosa").string();
}

struct Outcome {
    int status = -1;
    std::string out;
};

Outcome run(const std::string& args) {
    Outcome r;
    const std::string command = rosaProgram() + " " + args + " 2>/dev/null";
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr)
        return r;
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0)
        r.out.append(buf, n);
    const int status = pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

class SimProcess {
  public:
    explicit SimProcess(const fs::path& link) : link_(link) {
        const std::string program = rosaProgram();
        std::vector<std::string> args = {
            program,        "ptu-sim", "--link",          link.string(),
            "--time-scale", "20",      "--reset-seconds", "10"};
        std::vector<char*> argv;
        for (auto& a : args)
            argv.push_back(a.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
        if (posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ) != 0)
            pid_ = -1;
        posix_spawn_file_actions_destroy(&actions);
    }
    ~SimProcess() { stop(SIGKILL); }
    bool ready() const {
        return testing::eventually([&] { return fs::exists(link_); }, 5000ms);
    }
    int stop(int signal) {
        if (pid_ <= 0)
            return -1;
        kill(pid_, signal);
        int status = 0;
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }

  private:
    fs::path link_;
    pid_t pid_ = -1;
};

TEST(PtuCli, StatusMoveRefusalRawAndCleanShutdown) {
    rosa::testing::TempDir dir;
    const fs::path link = dir.path() / "ptu";
    SimProcess sim(link);
    ASSERT_TRUE(sim.ready());
    const std::string port = "--port " + link.string();

    Outcome status = run("ptu " + port + " status --json");
    ASSERT_EQ(status.status, 0);
    const auto s = nlohmann::json::parse(status.out);
    for (const char* key :
         {"pan_deg", "tilt_deg", "pan_limits_deg", "tilt_limits_deg", "resolution_arcsec"}) {
        EXPECT_TRUE(s.contains(key)) << key;
    }
    EXPECT_DOUBLE_EQ(s["resolution_arcsec"][0].get<double>(), 46.2857);
    EXPECT_GE(s["pan_limits_deg"][0].get<double>(), -160.0);
    EXPECT_LE(s["tilt_limits_deg"][1].get<double>(), 30.0);

    Outcome move = run("ptu " + port + " move --pan 20 --tilt -5 --wait --json");
    ASSERT_EQ(move.status, 0);
    const auto m = nlohmann::json::parse(move.out);
    EXPECT_NEAR(m["pan_deg"].get<double>(), 20.0, 0.0065);
    EXPECT_NEAR(m["tilt_deg"].get<double>(), -5.0, 0.0065);

    Outcome refused = run("ptu " + port + " move --pan 200 --json");
    EXPECT_EQ(refused.status, 1);
    const auto r = nlohmann::json::parse(refused.out);
    EXPECT_TRUE(r["refused"].get<bool>());
    EXPECT_NEAR(r["pan_deg"].get<double>(), 20.0, 0.0065);  // it stayed where it was

    Outcome raw = run("ptu " + port + " raw PR --json");
    ASSERT_EQ(raw.status, 0);
    EXPECT_EQ(nlohmann::json::parse(raw.out)["reply"], "* 46.2857");
    EXPECT_EQ(run("ptu " + port + " raw POS").status, 1);

    EXPECT_EQ(run("ptu " + port + " move").status, 2);  // usage: neither --pan nor --tilt
    EXPECT_EQ(run("ptu " + port + " move --pan abc").status, 2);
    EXPECT_EQ(run("ptu --port /dev/rosa-none status").status, 1);

    EXPECT_EQ(sim.stop(SIGTERM), 0);
    EXPECT_FALSE(fs::exists(fs::symlink_status(link)));  // the link went with it
}

TEST(PtuCli, SimulatorRefusesToReplaceAFile) {
    rosa::testing::TempDir dir;
    const fs::path file = dir.path() / "notes.txt";
    std::FILE* f = std::fopen(file.c_str(), "w");
    std::fputs("keep", f);
    std::fclose(f);
    Outcome r = run("ptu-sim --link " + file.string());
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(fs::file_size(file), 4u);
    EXPECT_EQ(run("ptu-sim --link " + (dir.path() / "x").string() + " --fault noise").status, 2);
    EXPECT_EQ(run("ptu-sim --link " + (dir.path() / "x").string() + " --model 46-99").status, 2);
}

}  // namespace
}  // namespace rosa::ptu
