// `rosa hub` and `rosa hubctl` as an operator or a script runs them.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hub_test_util.h"
#include "rosa/testing/paths.h"

namespace rosa::hub {

using namespace std::chrono_literals;
namespace {

using namespace testing;

struct CommandRun {
    int status = -1;
    std::string out;
};

CommandRun run(const std::string& command) {
    CommandRun r;
    FILE* pipe = popen((command + " 2>/dev/null").c_str(), "r");
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr)
        r.out += buffer.data();
    const int raw = pclose(pipe);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
}

class HubCli : public ::testing::Test {
  protected:
    void SetUp() override {
        rosa_ = ROSA_PROGRAM;
        secret_ = (dir_.path() / "secret").string();
        std::ofstream(secret_) << kSecret << "\n";
        chmod(secret_.c_str(), 0600);
        server_ = std::make_unique<Server>(fastServerOptions());
        server_->start();
        ctl_ = rosa_ + " hubctl --hub 127.0.0.1:" + std::to_string(server_->port()) +
               " --secret-file " + secret_;
    }
    rosa::testing::TempDir dir_;
    std::string rosa_, secret_, ctl_;
    std::unique_ptr<Server> server_;
};

TEST_F(HubCli, SendListPingAndStats) {
    auto rover = connectClient(server_->port(), "rosad");
    ASSERT_TRUE(rover->declareServices({Service{100, 0, Service::Role::Accepts, "marker"}}));
    CommandRun send =
        run(ctl_ + " --name ops send --to rosad --major 100 --minor 3 --data 'on rear' --json");
    ASSERT_EQ(send.status, 0) << send.out;
    EXPECT_EQ(nlohmann::json::parse(send.out)["status"], "queued");
    auto m = rover->receive({}, 2s);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->payloadText(), "on rear");
    EXPECT_EQ(m->minor, 3);
    EXPECT_EQ(m->senderName, "ops");

    CommandRun byId =
        run(ctl_ + " send --to " + std::to_string(rover->id()) + " --major 100 --minor 0 --data x");
    EXPECT_EQ(byId.status, 0);
    EXPECT_EQ(run(ctl_ + " send --to nobody --major 100 --minor 0 --data x").status, 1);
    EXPECT_EQ(run(ctl_ + " send --to rosad --major 100 --minor 0").status, 0) << "empty payload";
    EXPECT_EQ(run(ctl_ + " send --to rosad --major 100 --minor 0 --data a --file b").status, 2);
    // An ID beyond 32 bits is refused, not wrapped onto ID 1 (4294967297 = 2^32 + 1).
    EXPECT_EQ(run(ctl_ + " send --to 4294967297 --major 100 --minor 0 --data x").status, 2);
    EXPECT_EQ(run(ctl_ + " send --to 0 --major 100 --minor 0 --data x").status, 2);
    // hubctl's seconds are checked as used too.
    for (const char* timeout : {"1e308", "nan", "1e-300", "-1"})
        EXPECT_EQ(run(ctl_ + " --timeout " + timeout + " list").status, 2) << timeout;
    EXPECT_EQ(run(ctl_ + " subscribe --major 100 --wait 1e308").status, 2);
    EXPECT_EQ(run(ctl_ + " subscribe --major 100 --wait nan").status, 2);

    CommandRun list = run(ctl_ + " list --json");
    ASSERT_EQ(list.status, 0);
    const auto modules = nlohmann::json::parse(list.out)["modules"];
    bool found = false;
    for (const auto& entry : modules) {
        if (entry["name"] == "rosad") {
            found = true;
            EXPECT_EQ(entry["id"], rover->id());
            EXPECT_EQ(entry["services"][0]["role"], "accepts");
        }
    }
    EXPECT_TRUE(found) << list.out;

    CommandRun ping = run(ctl_ + " ping rosad --json");
    ASSERT_EQ(ping.status, 0);
    EXPECT_GT(nlohmann::json::parse(ping.out)["rtt_ms"][0].get<double>(), 0.0);
    EXPECT_EQ(run(ctl_ + " ping nobody").status, 1);

    CommandRun stats = run(ctl_ + " stats --json");
    ASSERT_EQ(stats.status, 0);
    EXPECT_GE(nlohmann::json::parse(stats.out)["totals"]["messages_in"].get<int>(), 3);
    const auto memory = nlohmann::json::parse(stats.out)["memory"];
    EXPECT_EQ(memory["budget_bytes"].get<std::size_t>(), ServerOptions{}.memoryBudget);
    EXPECT_LE(memory["held_bytes"].get<std::size_t>(), memory["budget_bytes"].get<std::size_t>());
    const CommandRun text = run(ctl_ + " stats");
    ASSERT_EQ(text.status, 0);
    EXPECT_NE(text.out.find("memory "), std::string::npos) << text.out;
    EXPECT_NE(text.out.find(" of 128.0 MiB"), std::string::npos) << text.out;
}

TEST_F(HubCli, SubscribePrintsOneJsonObjectPerMessage) {
    auto rover = connectClient(server_->port(), "rosad");
    const std::string out = (dir_.path() / "sub.out").string();
    const std::string err = (dir_.path() / "sub.err").string();
    const pid_t pid = fork();
    if (pid == 0) {
        const std::string command = ctl_ +
                                    " --name watcher subscribe --major 101 --from rosad "
                                    "--count 2 --wait 10 > " +
                                    out + " 2> " + err;
        execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
        _exit(127);
    }
    // Publish once the subscription is in place.
    ASSERT_TRUE(eventually([&] {
        for (const auto& m : rover->listModules()) {
            if (m.name == "watcher")
                return true;
        }
        return false;
    }));
    ASSERT_TRUE(eventually([&] {
        const auto stats = server_->stats();
        for (const auto& m : stats["per_module"]) {
            if (m["name"] == "watcher" && !m["subscriptions"].empty())
                return true;
        }
        return false;
    }));
    ASSERT_TRUE(rover->publish(101, 1, Message::bytes("{\"leds\":{}}"), Delivery::Reliable));
    ASSERT_TRUE(rover->publish(101, 2, {0xFF, 0x00, 0x80}, Delivery::Reliable));
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    std::ifstream in(out);
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    const auto a = nlohmann::json::parse(first);
    EXPECT_EQ(a["major"], 101);
    EXPECT_EQ(a["minor"], 1);
    EXPECT_EQ(a["sender"], "rosad");
    EXPECT_EQ(a["data"], "{\"leds\":{}}");
    const auto b = nlohmann::json::parse(second);
    EXPECT_EQ(b["data_base64"], "/wCA");
    EXPECT_FALSE(b.contains("data"));
}

TEST_F(HubCli, SubscribeResubscribesWhenTheHubRestarts) {
    const std::uint16_t port = server_->port();
    auto rover = connectClient(port, "rosad");
    const std::string out = (dir_.path() / "sub.out").string();
    const std::string err = (dir_.path() / "sub.err").string();
    const pid_t pid = fork();
    if (pid == 0) {
        const std::string command = ctl_ + " --name watcher subscribe --major 101 --count 2 " +
                                    "--wait 20 > " + out + " 2> " + err;
        execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
        _exit(127);
    }
    auto watcherSubscribed = [](const Server& hub) {
        const auto stats = hub.stats();
        for (const auto& m : stats["per_module"]) {
            if (m["name"] == "watcher" && !m["subscriptions"].empty())
                return true;
        }
        return false;
    };
    auto errors = [&] {
        std::ifstream in(err);
        return std::string((std::istreambuf_iterator<char>(in)), {});
    };
    ASSERT_TRUE(eventually([&] { return watcherSubscribed(*server_); })) << errors();
    ASSERT_TRUE(rover->publish(101, 0, Message::bytes("before"), Delivery::Reliable));
    ASSERT_TRUE(eventually([&] { return std::ifstream(out).peek() != EOF; }));

    server_->stop();
    ServerOptions again = fastServerOptions();
    again.listen.port = port;
    server_ = std::make_unique<Server>(again);
    server_->start();
    ASSERT_TRUE(eventually([&] { return watcherSubscribed(*server_) && rover->connected(); }, 10s));
    ASSERT_TRUE(rover->publish(101, 0, Message::bytes("after"), Delivery::Reliable));
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    std::ifstream in(out);
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    EXPECT_EQ(nlohmann::json::parse(first)["data"], "before");
    EXPECT_EQ(nlohmann::json::parse(second)["data"], "after");
    const std::string said = errors();
    EXPECT_NE(said.find("resubscribed"), std::string::npos) << said;
}

TEST_F(HubCli, TheHubRefusesABadSecretFileAndStopsOnSigterm) {
    const std::string loose = (dir_.path() / "loose").string();
    std::ofstream(loose) << "a-long-enough-deployment-secret\n";
    chmod(loose.c_str(), 0644);
    EXPECT_EQ(run(rosa_ + " hub --listen 127.0.0.1:0 --secret-file " + loose).status, 1);
    EXPECT_EQ(run(rosa_ + " hub --listen 127.0.0.1:0 --secret-file /nonexistent").status, 1);
    EXPECT_EQ(run(rosa_ + " hub --listen nonsense --secret-file " + secret_).status, 2);
    EXPECT_EQ(run(ctl_ + " --name 'bad name' list").status, 2);

    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 1);
        ::close(fds[0]);
        execl(rosa_.c_str(), rosa_.c_str(), "hub", "--listen", "127.0.0.1:0", "--secret-file",
              secret_.c_str(), "--log-level", "warn", nullptr);
        _exit(127);
    }
    ::close(fds[1]);
    FILE* out = fdopen(fds[0], "r");
    char line[256] = {};
    ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
    const std::string text = line;
    const auto colon = text.rfind(':');
    ASSERT_NE(colon, std::string::npos) << text;
    const int port = std::stoi(text.substr(colon + 1));
    auto client = connectClient(static_cast<std::uint16_t>(port), "probe");
    EXPECT_TRUE(client->ping(""));
    kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    std::fclose(out);
}

// Issue 22: `--handshake-timeout 1e308` (or nan), `--peer-timeout 1e308`: the hub started,
// then refused every client. Every flag is checked as the hub uses it, before it listens:
// exit 2 naming the flag. (`timeout 10`: a value taken would leave the hub running.)
TEST_F(HubCli, FlagsThatWouldDefeatTheirRuleAreRefusedAtStartWithExit2) {
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"--handshake-timeout", "1e308"}, {"--handshake-timeout", "nan"},
        {"--handshake-timeout", "inf"},   {"--handshake-timeout", "1e-300"},  // 0 ns once converted
        {"--peer-timeout", "1e308"},      {"--peer-timeout", "-1"},
        {"--write-timeout", "0"},         {"--frame-timeout", "1e-300"},
        {"--heartbeat", "0.0000001"},  // 100 ns: 0 ms on the wire
        {"--peer-timeout", "1"},       // not longer than --heartbeat 2
        {"--queue-limit", "-1"},       // CLI11 took it as SIZE_MAX
        {"--queue-limit", "0"},           {"--queue-limit", "1.5"},
        {"--max-payload", "4294967295"},  // + 1024 wrapped the decoder's limit
        {"--max-payload", "0"},           {"--max-connections", "99999999999999999999"},
        {"--max-connections", "0"},       {"--receiver-limit", "nan"},
        {"--receiver-limit", "1e308"},    {"--memory-budget", "1"},  // under --receiver-limit
        {"--memory-budget", "nan"},       {"--memory-budget", "-5"},
        {"--log-level", "loud"},
    };
    auto expectRefused = [&](const std::string& program, const std::string& flag,
                             const std::string& value) {
        const std::string command = "timeout 10 " + program +
                                    " --listen 127.0.0.1:0 --secret-file " + secret_ + " " + flag +
                                    " " + value;
        std::string out;
        FILE* pipe = popen((command + " 2>&1").c_str(), "r");
        std::array<char, 4096> buffer{};
        while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr)
            out += buffer.data();
        const int raw = pclose(pipe);
        EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 2) << command << "\n" << out;
        EXPECT_NE(out.find(flag), std::string::npos) << command << "\n" << out;
        EXPECT_EQ(out.find("listening"), std::string::npos) << command << "\n" << out;
    };
    for (const auto& [flag, value] : bad)
        expectRefused(ROSA_HUB_PROGRAM, flag, value);
    // `rosa hub` shares the same checks (hub_program); the three, through it too.
    expectRefused(rosa_ + " hub", "--handshake-timeout", "1e308");
    expectRefused(rosa_ + " hub", "--handshake-timeout", "nan");
    expectRefused(rosa_ + " hub", "--peer-timeout", "1e308");
}

}  // namespace
}  // namespace rosa::hub
