// rosad's loop in-process: dispatch by major type, ticks, link loss and return, stop.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "rosa/rosad/config.h"
#include "rosa/rosad/daemon.h"
#include "rosa/testing/paths.h"
#include "support.h"

namespace rosa::rosad {
namespace {

using namespace std::chrono_literals;
using testing::waitFor;

// A module that records what the daemon does to it.
class RecordingModule final : public Module {
  public:
    struct Log {
        std::mutex mutex;
        std::vector<std::string> payloads;
        std::vector<bool> linkChanges;
        std::atomic<int> ticks{0};
        std::atomic<bool> started{false};
        std::atomic<bool> stopped{false};
    };
    RecordingModule(std::string name, std::uint16_t major, std::shared_ptr<Log> log)
        : name_(std::move(name)), major_(major), log_(std::move(log)) {}
    std::string name() const override { return name_; }
    std::vector<std::uint16_t> handledMajors() const override { return {major_}; }
    void start(ModuleContext& context) override {
        EXPECT_TRUE(context.hub.connected());
        EXPECT_EQ(context.config.value("colour", ""), "blue");
        log_->started = true;
    }
    void handle(const hub::Message& message) override {
        std::lock_guard lock(log_->mutex);
        log_->payloads.push_back(message.payloadText());
    }
    void tick(TimePoint) override { ++log_->ticks; }
    void stop() override { log_->stopped = true; }
    void linkChanged(bool lost) override {
        std::lock_guard lock(log_->mutex);
        log_->linkChanges.push_back(lost);
    }
    std::vector<hub::Service> services() const override {
        return {{major_, 0, hub::Service::Role::Accepts, "recording"}};
    }

  private:
    std::string name_;
    std::uint16_t major_;
    std::shared_ptr<Log> log_;
};

DaemonConfig configFor(std::uint16_t port) {
    DaemonConfig config;
    config.hub = {"127.0.0.1", port};
    config.modules = {{"recorder", {{"colour", "blue"}}}};
    return config;
}

TEST(RosadDaemon, DispatchesByMajorTicksAndStops) {
    auto server = testing::startHub();
    auto log = std::make_shared<RecordingModule::Log>();
    Daemon daemon(configFor(server->port()), testing::kSecret);
    daemon.addModule(std::make_unique<RecordingModule>("recorder", 900, log));
    std::thread loop([&] { daemon.run(); });
    ASSERT_TRUE(waitFor([&] { return daemon.running(); }));
    EXPECT_TRUE(log->started);

    auto ground = testing::connectGround(server->port(), "ground");
    EXPECT_EQ(ground->send("rosad", 900, 1, hub::Message::bytes("first")), hub::SendStatus::Queued);
    EXPECT_EQ(ground->send("rosad", 901, 1, hub::Message::bytes("nobody's")),
              hub::SendStatus::Queued);
    EXPECT_EQ(ground->send("rosad", 900, 2, hub::Message::bytes("second")),
              hub::SendStatus::Queued);
    ASSERT_TRUE(waitFor([&] {
        std::lock_guard lock(log->mutex);
        return log->payloads.size() == 2;
    }));
    {
        std::lock_guard lock(log->mutex);
        EXPECT_EQ(log->payloads, (std::vector<std::string>{"first", "second"}));
    }
    ASSERT_TRUE(waitFor([&] { return daemon.stats().unhandled == 1; }));
    ASSERT_TRUE(waitFor([&] { return log->ticks.load() >= 5; }));

    // The module's services are on the hub for ground modules to discover.
    const auto found = ground->discover(900, hub::Service::Role::Accepts);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].name, "rosad");

    daemon.requestStop();
    loop.join();
    EXPECT_TRUE(log->stopped);
    EXPECT_FALSE(daemon.running());
}

TEST(RosadDaemon, TellsModulesWhenTheLinkIsLostAndWhenItIsBack) {
    auto server = testing::startHub();
    const std::uint16_t port = server->port();
    auto log = std::make_shared<RecordingModule::Log>();
    DaemonConfig config = configFor(port);
    Daemon daemon(config, testing::kSecret);
    daemon.addModule(std::make_unique<RecordingModule>("recorder", 900, log));
    std::thread loop([&] { daemon.run(); });
    ASSERT_TRUE(waitFor([&] { return daemon.running(); }));

    server.reset();  // the hub goes away
    ASSERT_TRUE(waitFor([&] {
        std::lock_guard lock(log->mutex);
        return log->linkChanges.size() == 1;
    }));
    {
        std::lock_guard lock(log->mutex);
        EXPECT_TRUE(log->linkChanges[0]) << "lost";
    }
    EXPECT_EQ(daemon.stats().linkLosses, 1u);

    server = testing::startHub(port);  // and comes back on the same port
    ASSERT_TRUE(waitFor(
        [&] {
            std::lock_guard lock(log->mutex);
            return log->linkChanges.size() == 2;
        },
        10s));
    {
        std::lock_guard lock(log->mutex);
        EXPECT_FALSE(log->linkChanges[1]) << "back";
    }
    // Messages flow again after the reconnect.
    auto ground = testing::connectGround(port, "ground");
    ASSERT_TRUE(waitFor([&] {
        return ground->send("rosad", 900, 1, hub::Message::bytes("again")) ==
               hub::SendStatus::Queued;
    }));
    ASSERT_TRUE(waitFor([&] {
        std::lock_guard lock(log->mutex);
        return !log->payloads.empty() && log->payloads.back() == "again";
    }));
    daemon.requestStop();
    loop.join();
}

TEST(RosadDaemon, WaitsForAHubThatIsNotUpYetAndStopsWhileWaiting) {
    auto probe = testing::startHub();
    const std::uint16_t port = probe->port();
    probe.reset();  // a port nobody listens on now
    Daemon daemon(configFor(port), testing::kSecret);
    std::thread loop([&] { daemon.run(); });
    daemon.requestStop();
    loop.join();  // returns although the hub never came
    EXPECT_FALSE(daemon.running());
}

// Regression: a second connect() on the client whose first one failed never returned.
TEST(RosadDaemon, ConnectsWhenTheHubComesUpLaterAndStillStops) {
    auto probe = testing::startHub();
    const std::uint16_t port = probe->port();
    probe.reset();
    auto log = std::make_shared<RecordingModule::Log>();
    Daemon daemon(configFor(port), testing::kSecret);
    daemon.addModule(std::make_unique<RecordingModule>("recorder", 900, log));
    std::thread loop([&] { daemon.run(); });
    ASSERT_TRUE(waitFor([&] { return daemon.linkState() == hub::LinkState::Disconnected; }));
    std::this_thread::sleep_for(50ms);  // let the first attempt fail (not a wait for a result)
    auto server = testing::startHub(port);
    ASSERT_TRUE(waitFor([&] { return daemon.running(); }, 10s));
    EXPECT_TRUE(log->started);
    daemon.requestStop();
    loop.join();
    EXPECT_TRUE(log->stopped);
}

TEST(RosadDaemon, AWrongSecretIsAnErrorNotARetry) {
    auto server = testing::startHub();
    Daemon daemon(configFor(server->port()), "not-the-deployment-secret");
    EXPECT_THROW(daemon.run(), hub::HubError);
}

TEST(RosadDaemon, TwoModulesCannotHandleTheSameMajor) {
    Daemon daemon(configFor(1), testing::kSecret);
    auto log = std::make_shared<RecordingModule::Log>();
    daemon.addModule(std::make_unique<RecordingModule>("a", 900, log));
    EXPECT_THROW(daemon.addModule(std::make_unique<RecordingModule>("b", 900, log)),
                 std::invalid_argument);
}

TEST(RosadConfig, ReadsThePackagedExample) {
    const DaemonConfig config =
        loadConfig(std::filesystem::path(ROSA_SOURCE_DIR_FOR_TESTS) / "packaging/rosad.json");
    EXPECT_EQ(config.hub.toString(), "192.168.1.10:5600");
    EXPECT_EQ(config.name, "rosad");
    EXPECT_TRUE(config.moduleEnabled("marker"));
    EXPECT_TRUE(config.moduleEnabled("mobility"));
    EXPECT_EQ(config.moduleSection("marker").value("port", ""), "/dev/rosa-marker");
}

TEST(RosadConfig, RefusesMistakesNamingTheKey) {
    auto refusal = [](const char* text) {
        try {
            configFromJson(nlohmann::json::parse(text));
        } catch (const std::invalid_argument& error) {
            return std::string(error.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(refusal(R"({"hubb": "x:1"})").find("hubb"), std::string::npos);
    EXPECT_NE(refusal(R"({"hub": "nohost"})").find("hub"), std::string::npos);
    EXPECT_NE(refusal(R"({"tick_ms": 500})").find("tick_ms"), std::string::npos);
    EXPECT_NE(refusal(R"({"modules": {"marker": {"enabled": "yes"}}})").find("marker.enabled"),
              std::string::npos);
    EXPECT_EQ(refusal(R"({"modules": {"mobility": {"enabled": false}}})"), "accepted");
    const DaemonConfig off =
        configFromJson(nlohmann::json::parse(R"({"modules": {"mobility": {"enabled": false}}})"));
    EXPECT_FALSE(off.moduleEnabled("mobility"));
    EXPECT_TRUE(off.moduleEnabled("marker"));
}

// A whole number is checked as the number it is: get<int>() wrapped 4294967301 to 5.
TEST(RosadConfig, TheTickIsCheckedBeforeItIsNarrowed) {
    for (const char* text :
         {R"({"tick_ms": 4294967301})", R"({"tick_ms": 18446744073709551615})",
          R"({"tick_ms": -4294967291})", R"({"tick_ms": 5.0})", R"({"tick_ms": 0})"}) {
        EXPECT_THROW(configFromJson(nlohmann::json::parse(text)), std::invalid_argument) << text;
    }
    EXPECT_EQ(configFromJson(nlohmann::json::parse(R"({"tick_ms": 5})")).tickPeriod,
              std::chrono::milliseconds(5));
}

// The bounded reader: only a regular file, only so large, only so deep.
TEST(RosadConfig, OnlyARegularFileOfBoundedSizeAndDepthIsRead) {
    rosa::testing::TempDir dir;
    const auto zero = dir.path() / "zero.json";
    std::filesystem::create_symlink("/dev/zero", zero);
    EXPECT_THROW(loadConfig(zero), std::runtime_error);
    const auto fifo = dir.path() / "fifo.json";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_THROW(loadConfig(fifo), std::runtime_error);  // and never blocks
    const auto big = dir.path() / "big.json";
    std::ofstream(big) << "{\"name\": \"" << std::string(kMaxConfigBytes, 'x') << "\"}";
    EXPECT_THROW(loadConfig(big), std::runtime_error);
    const auto deep = dir.path() / "deep.json";
    std::ofstream(deep) << "{\"modules\": " << std::string(100000, '[') << std::string(100000, ']')
                        << "}";
    try {
        loadConfig(deep);
        ADD_FAILURE() << "a 100000-deep document was taken";
    } catch (const std::runtime_error& error) {
        EXPECT_NE(std::string(error.what()).find("nested"), std::string::npos) << error.what();
    }
}

}  // namespace
}  // namespace rosa::rosad
