// The ground side's board link, both ways to the board: SerialMarkerLink on the board
// simulator over a real pty, and HubMarkerLink through a real hub to rosad's marker module
// driving the simulator on another pty. The same tests run on both (one interface).
#include <gtest/gtest.h>

#include <poll.h>
#include <sys/stat.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "rosa/hub/server.h"
#include "rosa/marker/simulator.h"
#include "rosa/marker_client/hub_link.h"
#include "rosa/marker_client/serial_link.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_marker/marker_module.h"
#include "rosa/serial/byte_stream.h"
#include "rosa/testing/paths.h"

namespace rosa::marker_client {
namespace {

using namespace std::chrono_literals;
using marker::BoardEvent;
using marker::LedState;

const std::string kSecret = "marker-client-test-secret-0123456789";

// Waits on the link's descriptor (no sleeping) until `wanted` is among its news, keeping
// every event seen in `seen`.
bool awaitNews(MarkerLink& link, const std::function<bool(const BoardEvent&)>& wanted,
               std::vector<BoardEvent>* seen = nullptr, Duration timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        for (BoardEvent& event : link.takeNews().events) {
            const bool found = wanted(event);
            if (seen)
                seen->push_back(event);
            if (found)
                return true;
        }
        pollfd fd{link.eventFd(), POLLIN, 0};
        ::poll(&fd, 1, 100);
    }
    return false;
}

bool resultOf(const BoardEvent& event, std::uint64_t id) {
    return event.kind == BoardEvent::Kind::Result && event.id == id;
}

// A board behind a link: either the link's own serial port, or rosad's through the hub.
struct Rig {
    virtual ~Rig() = default;
    virtual std::unique_ptr<MarkerLink> makeLink() = 0;
    // Commands the board answered that the rig itself did not cause (rosad's status polls
    // are made rare, so this is every command a link sent).
    std::uint64_t answered() const { return board.commandsAnswered(); }
    marker::PtyBoardSimulator board;
};

struct SerialRig : Rig {
    std::unique_ptr<MarkerLink> makeLink() override {
        SerialLinkOptions options;
        options.port = board.devicePath();
        // No status polls on this clock unless a test advances it.
        return std::make_unique<SerialMarkerLink>(options, clock);
    }
    ManualClock clock;
};

struct HubRig : Rig {
    HubRig() {
        hub::ServerOptions options;
        options.secret = kSecret;
        server = std::make_unique<hub::Server>(options);
        server->start();
        secretPath = dir.path() / "hub.secret";
        std::ofstream(secretPath) << kSecret << "\n";
        ::chmod(secretPath.c_str(), 0600);
        rosad::DaemonConfig config;
        config.hub = {"127.0.0.1", server->port()};
        // rosad asks the board for its state once a minute: what the board answers is ours.
        config.modules = {{"marker", {{"port", board.devicePath()}, {"status_period_ms", 60000}}}};
        daemon = std::make_unique<rosad::Daemon>(config, kSecret);
        daemon->addModule(rosad_marker::makeMarkerModule());
        loop = std::thread([this] { daemon->run(); });
    }
    ~HubRig() override {
        daemon->requestStop();
        loop.join();
    }
    HubLinkOptions linkOptions() const {
        HubLinkOptions options;
        options.hub = {"127.0.0.1", server->port()};
        options.secretFile = secretPath.string();
        options.moduleName = "marker-client-test";
        return options;
    }
    std::unique_ptr<MarkerLink> makeLink() override {
        return std::make_unique<HubMarkerLink>(linkOptions());
    }
    rosa::testing::TempDir dir;
    std::filesystem::path secretPath;
    std::unique_ptr<hub::Server> server;
    std::unique_ptr<rosad::Daemon> daemon;
    std::thread loop;
};

class EveryLink : public ::testing::TestWithParam<std::string> {
  protected:
    void SetUp() override {
        if (GetParam() == "serial")
            rig_ = std::make_unique<SerialRig>();
        else
            rig_ = std::make_unique<HubRig>();
        link_ = rig_->makeLink();
        // rosad opens its board on its own time: open() is retried until rosad is there.
        const auto deadline = std::chrono::steady_clock::now() + 5s;
        while (true) {
            try {
                link_->open();
                break;
            } catch (const LinkError& error) {
                if (std::chrono::steady_clock::now() > deadline)
                    FAIL() << error.what();
                std::this_thread::yield();
            }
        }
        // The board's first state: it answered.
        ASSERT_TRUE(awaitNews(*link_, [](const BoardEvent& e) { return e.boardOk; }));
    }
    std::unique_ptr<Rig> rig_;
    std::unique_ptr<MarkerLink> link_;
};

TEST_P(EveryLink, SetLedReturnsOnceTheBoardHoldsIt) {
    link_->setLed(Led::Middle, true, 120);
    EXPECT_EQ(rig_->board.state()[Led::Middle], (LedState{true, 120}));
    link_->setLed(Led::Front, true, -1);  // its remembered level
    EXPECT_EQ(rig_->board.state()[Led::Front], (LedState{true, 0}));
    link_->allOff();
    for (Led led : kAllLeds)
        EXPECT_FALSE(rig_->board.state()[led].on) << ledName(led);
    EXPECT_EQ(rig_->board.state()[Led::Middle].brightness, 120);  // kept while off
}

TEST_P(EveryLink, ARepeatedLedCommandIsNotSentAgain) {
    link_->setLed(Led::Rear, true, 200);
    const std::uint64_t answered = rig_->answered();
    const std::uint64_t bytes = link_->lineBytes();
    const std::uint64_t commands = link_->boardCommands();
    link_->setLed(Led::Rear, true, 200);  // as the board holds it
    link_->setLed(Led::Rear, true, -1);
    EXPECT_EQ(link_->lineBytes(), bytes);
    EXPECT_EQ(link_->boardCommands(), commands);
    EXPECT_EQ(rig_->answered(), answered);  // nothing went to the board
    link_->setLed(Led::Rear, false, 200);   // the level is held: only "off" goes (11 bytes)
    EXPECT_EQ(link_->lineBytes(), bytes + 11);
    EXPECT_EQ(rig_->answered(), answered + 1);
    link_->forget();  // someone else may have changed it: sent again
    link_->setLed(Led::Rear, false, -1);
    EXPECT_EQ(rig_->answered(), answered + 2);
}

TEST_P(EveryLink, QueuedRequestsComeBackAsNewsWithTheBoardsOwnState) {
    marker::BoardRequest set;
    set.kind = marker::BoardRequest::Kind::Set;
    set.led = Led::Front;
    set.brightness = 90;
    set.on = true;
    const std::uint64_t id = link_->submit(set);
    std::vector<BoardEvent> seen;
    ASSERT_TRUE(awaitNews(
        *link_, [&](const BoardEvent& e) { return resultOf(e, id); }, &seen));
    const BoardEvent& result = seen.back();
    EXPECT_TRUE(result.ok) << result.error;
    EXPECT_TRUE(result.boardOk);
    EXPECT_EQ(result.port, rig_->board.devicePath());
    EXPECT_EQ(result.leds[Led::Front], (LedState{true, 90}));
    EXPECT_EQ(rig_->board.state()[Led::Front], (LedState{true, 90}));

    // A query: the board's whole state, read back from it.
    const std::uint64_t query = link_->submit(marker::BoardRequest{});
    ASSERT_TRUE(awaitNews(
        *link_, [&](const BoardEvent& e) { return resultOf(e, query); }, &seen));
    EXPECT_EQ(seen.back().leds, rig_->board.state());
}

TEST_P(EveryLink, ItSaysWhereTheBoardIs) {
    const std::string where = link_->location();
    if (GetParam() == "serial") {
        EXPECT_EQ(where, rig_->board.devicePath());
        EXPECT_EQ(link_->answerer(), "the board");
    } else {
        EXPECT_EQ(where.rfind("rosad on 127.0.0.1:", 0), 0u) << where;
        EXPECT_NE(where.find("(board on " + rig_->board.devicePath() + ")"), std::string::npos)
            << where;
        EXPECT_EQ(link_->answerer(), "rosad");
    }
    EXPECT_EQ(link_->statePeriod(), 1s);
}

INSTANTIATE_TEST_SUITE_P(MarkerClient, EveryLink,
                         ::testing::Values(std::string("serial"), std::string("hub")),
                         [](const auto& param) { return param.param; });

// Counts every byte that goes over a stream, both ways.
class CountingStream final : public serial::ByteStream {
  public:
    CountingStream(std::unique_ptr<serial::ByteStream> inner, std::atomic<std::uint64_t>& count)
        : inner_(std::move(inner)), count_(count) {}
    void write(std::string_view bytes) override {
        inner_->write(bytes);
        count_ += bytes.size();
    }
    std::string read(std::size_t maxBytes, std::chrono::milliseconds timeout) override {
        std::string bytes = inner_->read(maxBytes, timeout);
        count_ += bytes.size();
        return bytes;
    }
    void discardInput() override { inner_->discardInput(); }
    std::string description() const override { return inner_->description(); }

  private:
    std::unique_ptr<serial::ByteStream> inner_;
    std::atomic<std::uint64_t>& count_;
};

TEST(SerialMarkerLink, ItsByteCountIsWhatCrossedTheLine) {
    marker::PtyBoardSimulator board;
    std::atomic<std::uint64_t> onTheLine{0};
    ManualClock clock;  // no status polls
    SerialLinkOptions options;
    options.port = board.devicePath();
    options.opener = [&] {
        return std::make_unique<marker::MarkerBoard>(std::make_unique<CountingStream>(
            serial::openSerialPort(board.devicePath(), serial::markerSerialSettings()), onTheLine));
    };
    SerialMarkerLink link(options, clock);
    link.open();
    // Two states: the one open() read, and the worker's own when it took the board over.
    int states = 0;
    ASSERT_TRUE(awaitNews(link, [&](const BoardEvent& e) {
        return e.kind == BoardEvent::Kind::State && ++states == 2;
    }));
    const std::uint64_t before = onTheLine;
    link.setLed(Led::Front, true, 200);  // "BF200\r" "*F1200\r\n" "OF\r" "*F1200\r\n"
    EXPECT_EQ(onTheLine - before, 25u);
    EXPECT_EQ(link.lineBytes(), 25u);
    link.setLed(Led::Front, true, 200);
    link.setLed(Led::Front, true, -1);
    EXPECT_EQ(onTheLine - before, 25u);  // not a byte for what the board already holds
    link.setLed(Led::Front, false, 200);
    EXPECT_EQ(onTheLine - before, 36u);
    EXPECT_EQ(link.lineBytes(), onTheLine - before);
    EXPECT_EQ(link.boardCommands(), 3u);
}

TEST(SerialMarkerLink, TheStateIsReportedEveryPeriodEvenWhenNothingChanged) {
    marker::PtyBoardSimulator board;
    ManualClock clock;
    SerialLinkOptions options;
    options.port = board.devicePath();
    SerialMarkerLink link(options, clock);
    link.open();
    int states = 0;
    ASSERT_TRUE(awaitNews(link, [&](const BoardEvent& e) {
        return e.kind == BoardEvent::Kind::State && ++states == 2;
    }));
    // A sign of life each period, or an owner judging freshness would call the board gone.
    for (int period = 1; period <= 2; ++period) {
        (void)link.takeNews();  // what the earlier periods reported
        const std::uint64_t answered = board.commandsAnswered();
        clock.advance(options.statusPeriod);
        ASSERT_TRUE(awaitNews(
            link,
            [](const BoardEvent& e) { return e.kind == BoardEvent::Kind::State && e.boardOk; }))
            << "period " << period;
        // One status poll: the simulator counts it once its reply is on the line, which
        // may be a moment after the link has read the reply.
        const auto until = std::chrono::steady_clock::now() + 2s;
        while (board.commandsAnswered() < answered + 1 && std::chrono::steady_clock::now() < until)
            std::this_thread::yield();
        EXPECT_EQ(board.commandsAnswered(), answered + 1);
    }
}

TEST(SerialMarkerLink, AWrongPortIsRefusedNamingIt) {
    rosa::testing::TempDir dir;
    SerialLinkOptions options;
    options.port = (dir.path() / "no-board").string();
    SerialMarkerLink link(options);
    try {
        link.open();
        FAIL() << "opened " << options.port;
    } catch (const LinkError& error) {
        EXPECT_NE(std::string(error.what()).find("no-board"), std::string::npos) << error.what();
    }
    EXPECT_THROW(link.setLed(Led::Rear, true, 10), LinkError);
}

TEST(SerialMarkerLink, AnUnpluggedBoardIsReportedLostAndCommandsFail) {
    auto board = std::make_unique<marker::PtyBoardSimulator>();
    SerialLinkOptions options;
    options.port = board->devicePath();
    options.driver.replyTimeout = 100ms;
    SerialMarkerLink link(options);
    link.open();
    link.setLed(Led::Middle, true, 50);
    board.reset();
    std::vector<BoardEvent> seen;
    ASSERT_TRUE(awaitNews(
        link, [](const BoardEvent& e) { return !e.boardOk; }, &seen));
    EXPECT_FALSE(seen.back().error.empty());
    EXPECT_THROW(link.setLed(Led::Middle, false, -1), LinkError);
}

// A link that only carries out blocking commands (the LED Tracker's replay board).
struct InProcessBoard final : MarkerLink {
    void apply(Led led, bool on, std::optional<int> brightness) override {
        applied.push_back({led, on, brightness});
    }
    struct Applied {
        Led led;
        bool on;
        std::optional<int> brightness;
    };
    std::vector<Applied> applied;
};

TEST(MarkerLink, AnApplyOnlyLinkIsCachedAndRefusesQueuedRequestsSayingWhy) {
    InProcessBoard link;
    link.setLed(Led::Front, true, 40);
    link.setLed(Led::Front, true, 40);
    link.setLed(Led::Front, true, -1);
    ASSERT_EQ(link.applied.size(), 1u);
    EXPECT_EQ(link.applied[0].brightness, 40);
    EXPECT_THROW(link.setLed(Led::Front, true, 256), LinkError);
    EXPECT_EQ(link.applied.size(), 1u);

    const std::uint64_t id = link.submit(marker::BoardRequest{});
    std::vector<BoardEvent> seen;
    ASSERT_TRUE(awaitNews(
        link, [&](const BoardEvent& e) { return resultOf(e, id); }, &seen, 1s));
    EXPECT_FALSE(seen.back().ok);
    EXPECT_NE(seen.back().error.find("blocking commands only"), std::string::npos);
}

// The tracker's way: a hub client of its own, shared with other links, no open().
TEST(HubMarkerLink, BlockingCommandsOverABorrowedClient) {
    HubRig rig;
    hub::ClientOptions options;
    options.hub = {"127.0.0.1", rig.server->port()};
    options.secret = kSecret;
    options.moduleName = "tracker-like";
    hub::Client client(options);
    client.connect();
    HubMarkerLink link(client);
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (true) {  // until rosad has its board
        try {
            link.setLed(Led::Rear, true, 30);
            break;
        } catch (const LinkError& error) {
            ASSERT_LT(std::chrono::steady_clock::now(), deadline) << error.what();
        }
    }
    EXPECT_EQ(rig.board.state()[Led::Rear], (LedState{true, 30}));
    const std::uint64_t answered = rig.answered();
    link.setLed(Led::Rear, true, 30);
    EXPECT_EQ(rig.answered(), answered);
    EXPECT_TRUE(client.connected());  // the caller's client is left as it was
}

TEST(HubMarkerLink, AWrongSecretOrAMissingModuleIsNamed) {
    HubRig rig;
    const auto wrong = rig.dir.path() / "wrong.secret";
    std::ofstream(wrong) << "this-is-not-the-deployment-secret\n";
    ::chmod(wrong.c_str(), 0600);
    HubLinkOptions options = rig.linkOptions();
    options.secretFile = wrong.string();
    HubMarkerLink refused(options);
    try {
        refused.open();
        FAIL() << "a wrong secret was taken";
    } catch (const LinkError& error) {
        EXPECT_NE(std::string(error.what()).find("hub"), std::string::npos) << error.what();
    }
    options = rig.linkOptions();
    options.rover = "nobody";
    HubMarkerLink missing(options);
    try {
        missing.open();
        FAIL() << "found a module called nobody";
    } catch (const LinkError& error) {
        EXPECT_NE(std::string(error.what()).find("\"nobody\" is not on the hub"), std::string::npos)
            << error.what();
    }
    EXPECT_EQ(rig.board.state(), marker::BoardState{});
}

TEST(HubMarkerLink, FindsTheModuleByItsServiceWhenNoNameIsGiven) {
    HubRig rig;
    HubLinkOptions options = rig.linkOptions();
    options.rover.clear();
    HubMarkerLink link(options);
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (true) {
        try {
            link.open();
            break;
        } catch (const LinkError& error) {
            ASSERT_LT(std::chrono::steady_clock::now(), deadline) << error.what();
        }
    }
    EXPECT_EQ(link.answerer(), "rosad");
    link.setLed(Led::Middle, true, 10);
    EXPECT_TRUE(rig.board.state()[Led::Middle].on);
}

}  // namespace
}  // namespace rosa::marker_client
