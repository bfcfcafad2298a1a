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

#include "rosa/core/clock.h"
#include "rosa/ptu/simulator.h"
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

// Runs the program with stderr kept too (in `err`).
struct FullOutcome {
    int status = -1;
    std::string out, err;
};

FullOutcome runFull(const std::string& args, const fs::path& scratch) {
    const fs::path errFile = scratch / "stderr.txt";
    Outcome r;
    const std::string command = rosaProgram() + " " + args + " 2>" + errFile.string();
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr)
        return {};
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0)
        r.out.append(buf, n);
    const int status = pclose(pipe);
    FullOutcome full;
    full.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    full.out = r.out;
    if (std::FILE* f = std::fopen(errFile.c_str(), "r")) {
        while ((n = fread(buf, 1, sizeof buf, f)) > 0)
            full.err.append(buf, n);
        std::fclose(f);
    }
    return full;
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

// Issue 11: with bytes dropped on the line a reply can lose a digit ("* 1555" for
// "* 15555") and still parse. `move --wait` must then either report where the PTU really
// is (the simulator's own state) or fail; never "arrived" at an angle it is not at.
TEST(PtuCli, MoveWaitNeverReportsAWrongArrivalWhenBytesAreDropped) {
    rosa::testing::TempDir dir;
    int arrived = 0, failed = 0;
    // The drop patterns are deterministic; before the fix these gave one wrong "arrived" (303:
    // the pan position read as "* 556" for "* 1556", 7.15 degrees reported at 20) and errors
    // that did not say the PTU may be moving (the others). None of them loses the reply to `A` (a
    // 41 s wait).
    for (const int every : {163, 296, 303, 310, 317, 324, 331, 338}) {
        ScaledClock clock(20.0);
        SimulatorConfig config;
        config.faults = serial::parseFaults("drop=" + std::to_string(every));
        const fs::path link = dir.path() / ("ptu" + std::to_string(every));
        Simulator sim(config, clock, link);
        const FullOutcome r = runFull(
            "ptu --port " + link.string() + " --timeout 0.4 move --pan 20 --tilt -5 --wait --json",
            dir.path());
        const SimulatorState s = sim.state();
        if (r.status == 0) {
            ++arrived;
            const auto m = nlohmann::json::parse(r.out);
            const double degPerPos = 46.2857 / 3600;
            EXPECT_NEAR(m["pan_deg"].get<double>(), s.panPosition * degPerPos, 1e-6)
                << "drop=" << every << ": reported an arrival the PTU is not at";
            EXPECT_NEAR(m["tilt_deg"].get<double>(), s.tiltPosition * degPerPos, 1e-6)
                << "drop=" << every;
            EXPECT_NEAR(s.panPosition * degPerPos, 20.0, 0.0065) << "drop=" << every;
            EXPECT_NEAR(s.tiltPosition * degPerPos, -5.0, 0.0065) << "drop=" << every;
        } else {
            ++failed;
            EXPECT_EQ(r.status, 1) << r.err;
            EXPECT_FALSE(r.err.empty());
            // A move that was sent (the simulator has a target) says the PTU may be moving.
            if (s.panTarget != 0 || s.tiltTarget != 0) {
                EXPECT_THAT(r.err, ::testing::HasSubstr("may be moving")) << "drop=" << every;
            }
        }
    }
    EXPECT_GE(arrived, 1);  // the line is lossy, not dead: most moves get through
    std::printf("drop runs: %d arrived, %d failed\n", arrived, failed);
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

TEST(PtuCli, FlagsAreCheckedAsTheValuesUsed) {
    // Each a number that passes a naive check (positive, not negative) but is no usable
    // value once converted: refused as usage errors (2) before anything is opened.
    rosa::testing::TempDir dir;
    const std::string link = (dir.path() / "ptu").string();
    for (const char* flags : {"--timeout 1e-300", "--timeout nan", "--timeout 1e300",
                              "--reset-timeout 1e308", "--reset-timeout 0.0001"}) {
        EXPECT_EQ(run("ptu --port " + link + " " + flags + " status").status, 2) << flags;
    }
    for (const char* flags : {"--time-scale nan", "--time-scale 1e308", "--reset-seconds nan",
                              "--reset-seconds 1e308"}) {
        EXPECT_EQ(run("ptu-sim --link " + link + " " + flags).status, 2) << flags;
        EXPECT_FALSE(fs::exists(fs::symlink_status(link))) << flags;
    }
}

}  // namespace
}  // namespace rosa::ptu
