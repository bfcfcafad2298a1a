// `rosa vision` as a process, against rosad's camera module in-process: N frames stored
// from the shell, and a second run in the same folder continues the numbers.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "rosa/hub/server.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_camera/camera_module.h"
#include "rosa/testing/paths.h"

namespace rosa::rosad_camera {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSecret = "camera-cli-secret-0123456789";

struct CliRun {
    int status = -1;
    std::string out;
};

CliRun run(const std::string& arguments) {
    CliRun r;
    const std::string command = std::string(ROSA_CLI_PATH) + " " + arguments + " 2>/dev/null";
    FILE* pipe = ::popen(command.c_str(), "r");
    std::array<char, 4096> buffer{};
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
        r.out.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

TEST(RosaVisionCli, StoresNFramesAndASecondRunContinuesTheNumbers) {
    testing::TempDir dir;
    const fs::path secret = dir.path() / "hub.secret";
    std::ofstream(secret) << kSecret;
    ::chmod(secret.c_str(), 0600);
    hub::ServerOptions options;
    options.listen = {"127.0.0.1", 0};
    options.secret = kSecret;
    hub::Server server(options);
    server.start();
    rosad::DaemonConfig config;
    config.hub = {"127.0.0.1", server.port()};
    config.simulate = true;
    rosad::Daemon daemon(config, kSecret);
    daemon.addModule(makeCameraModule());
    std::thread loop([&] { daemon.run(); });
    struct Stop {
        rosad::Daemon& d;
        std::thread& t;
        ~Stop() {
            d.requestStop();
            t.join();
        }
    } stop{daemon, loop};

    const fs::path store = dir.path() / "frames";
    fs::create_directory(store);
    const std::string arguments = "vision --hub 127.0.0.1:" + std::to_string(server.port()) +
                                  " --secret-file " + secret.string() + " --store " +
                                  store.string() + " --base img --count 3 --rate 20 --json";
    for (int runIndex = 0; runIndex < 2; ++runIndex) {
        const CliRun r = run(arguments);
        ASSERT_EQ(r.status, 0) << r.out;
        const json doc = json::parse(r.out);
        ASSERT_EQ(doc.at("count"), 3);
        for (int i = 0; i < 3; ++i) {
            const fs::path path = doc.at("stored").at(i).at("path").get<std::string>();
            EXPECT_EQ(path, store / ("img" + std::to_string(3 * runIndex + i) + ".jpg"));
            EXPECT_GT(fs::file_size(path), 1000u);
            EXPECT_EQ(doc.at("stored").at(i).at("width"), 640);
        }
        EXPECT_TRUE(doc.at("error").is_null());
    }
    EXPECT_FALSE(fs::exists(store / "img6.jpg"));
}

TEST(RosaVisionCli, UsageErrorsExitTwo) {
    EXPECT_EQ(run("vision --secret-file /nonexistent").status, 2);  // no --store
    EXPECT_EQ(run("vision --secret-file /x --store /tmp --count 0").status, 2);
    EXPECT_EQ(run("vision --secret-file /x --store /tmp --base ../up").status, 2);
    EXPECT_EQ(run("vision --secret-file /x --store /tmp --hub nonsense").status, 2);
}

TEST(RosaVisionCli, NoHubIsAFailure) {
    testing::TempDir dir;
    const fs::path secret = dir.path() / "hub.secret";
    std::ofstream(secret) << kSecret;
    ::chmod(secret.c_str(), 0600);
    const CliRun r = run("vision --hub 127.0.0.1:1 --secret-file " + secret.string() + " --store " +
                         dir.path().string());
    EXPECT_EQ(r.status, 1);
}

}  // namespace
}  // namespace rosa::rosad_camera
