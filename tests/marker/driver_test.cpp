// The driver against a scripted board (exact bytes, noise, refusals, silence) and against
// the simulator on a real pty, with the wire faults every simulator offers.
#include <gtest/gtest.h>

#include <chrono>

#include "rosa/marker/board.h"
#include "rosa/marker/driver.h"
#include "rosa/marker/simulator.h"
#include "rosa/serial/faults.h"
#include "rosa/serial/scripted_stream.h"

namespace rosa::marker {
namespace {

using namespace std::chrono_literals;

// A scripted board that answers like the real one, through the shared model.
serial::ScriptedStream::Responder modelResponder(BoardModel& model, std::string noise = {}) {
    return [&model, noise, assembler = std::make_shared<LineAssembler>('\r', '\n', 8)](
               std::string_view written) mutable {
        std::string out;
        for (const auto& line : assembler->feed(written)) {
            if (!line.text.empty()) {
                out += noise + encodeReply(model.applyLine(line.text));
            }
        }
        return out;
    };
}

DriverOptions fast() {
    DriverOptions options;
    options.replyTimeout = 50ms;
    return options;
}

TEST(MarkerDriver, SendsTheDocumentedBytesAndReadsTheReply) {
    serial::ScriptedStream stream;
    BoardModel model;
    stream.setResponder(modelResponder(model));
    MarkerBoard board(stream, fast());
    EXPECT_EQ(board.setBrightness(Led::Front, 90), (LedState{false, 90}));
    EXPECT_EQ(stream.takeWritten(), "BF090\r");
    EXPECT_EQ(board.turnOn(Led::Front), (LedState{true, 90}));
    EXPECT_EQ(stream.takeWritten(), "OF\r");
    EXPECT_EQ(board.turnOff(Led::Front), (LedState{false, 90}));
    EXPECT_EQ(stream.takeWritten(), "XF\r");
    EXPECT_EQ(board.status()[Led::Front], (LedState{false, 90}));
    EXPECT_EQ(stream.takeWritten(), "S\r");
    EXPECT_EQ(board.identify(), "ROSA-MARKER 1");
}

TEST(MarkerDriver, RefusesALevelOutOfRangeWithoutSendingAnything) {
    serial::ScriptedStream stream;
    MarkerBoard board(stream, fast());
    try {
        board.setBrightness(Led::Middle, 300);
        FAIL();
    } catch (const std::invalid_argument& error) {
        EXPECT_NE(std::string(error.what()).find("300"), std::string::npos);
        EXPECT_NE(std::string(error.what()).find("middle"), std::string::npos);
    }
    EXPECT_EQ(stream.written(), "");
}

TEST(MarkerDriver, FindsTheReplyBehindLineNoise) {
    serial::ScriptedStream stream;
    BoardModel model;
    stream.setResponder(modelResponder(model, "\x85\xff!T* 1\r\nTP * Curr"));
    MarkerBoard board(stream, fast());
    EXPECT_EQ(board.turnOn(Led::Rear), (LedState{true, 0}));
    EXPECT_EQ(stream.written(), "OR\r");  // first attempt succeeded
}

TEST(MarkerDriver, SkipsAStaleReplyForAnotherLed) {
    serial::ScriptedStream stream;
    stream.setResponder([](std::string_view) { return std::string("*F1010\r\n*R1020\r\n"); });
    MarkerBoard board(stream, fast());
    EXPECT_EQ(board.turnOn(Led::Rear), (LedState{true, 20}));
}

TEST(MarkerDriver, ReportsTheBoardsRefusal) {
    serial::ScriptedStream stream;
    stream.setResponder([](std::string_view) { return std::string("!L\r\n"); });
    MarkerBoard board(stream, fast());
    try {
        board.turnOn(Led::Rear);
        FAIL();
    } catch (const BoardRefused& error) {
        EXPECT_EQ(error.code(), ErrorCode::UnknownLed);
        EXPECT_NE(std::string(error.what()).find("unknown LED"), std::string::npos);
    }
}

TEST(MarkerDriver, RetriesASilentBoardThenGivesUpNamingTheStream) {
    serial::ScriptedStream stream;
    int writes = 0;
    stream.setResponder([&](std::string_view) {
        ++writes;
        return writes < 3 ? std::string("garbage\r\n") : std::string("*SR0000M0000F0000\r\n");
    });
    MarkerBoard board(stream, fast());
    EXPECT_EQ(board.status(), BoardState{});       // third attempt answered
    EXPECT_EQ(stream.written(), "S\r\rS\r\rS\r");  // retries lead with a CR

    serial::ScriptedStream silent;
    MarkerBoard mute(silent, fast());
    try {
        mute.status();
        FAIL();
    } catch (const NoReply& error) {
        EXPECT_NE(std::string(error.what()).find("scripted stream"), std::string::npos);
        EXPECT_NE(std::string(error.what()).find("3 attempts"), std::string::npos);
    }
}

TEST(MarkerDriver, ALostLinkIsNotRetried) {
    serial::ScriptedStream stream;
    stream.failLink();
    MarkerBoard board(stream, fast());
    EXPECT_THROW(board.status(), serial::LinkLostError);
}

TEST(MarkerSimulator, SpendsTheLinesTimeOnTheInjectedClock) {
    serial::ScriptedStream line;
    ManualClock clock;
    BoardSimulator simulator(line, clock);
    line.feed("S\r");
    const TimePoint before = clock.now();
    EXPECT_EQ(simulator.poll(10ms), 1);
    EXPECT_EQ(line.takeWritten(), "*SR0000M0000F0000\r\n");
    // 2 bytes in, 19 bytes out at 2400 baud 8N1.
    EXPECT_EQ(clock.now() - before, kByteTime * 21);
}

TEST(MarkerSimulator, AnswersErrorsAndIgnoresEmptyLines) {
    serial::ScriptedStream line;
    ManualClock clock;
    BoardSimulator simulator(line, clock);
    line.feed("\r\nQ\rBR123456789012\rOR\r");
    EXPECT_EQ(simulator.poll(10ms), 3);
    EXPECT_EQ(line.takeWritten(), "!C\r\n!F\r\n*R1000\r\n");
    EXPECT_EQ(simulator.state()[Led::Rear], (LedState{true, 0}));
}

TEST(MarkerSimulator, AppliesTheFaultPlan) {
    serial::ScriptedStream line;
    ManualClock clock;
    SimulatorOptions options;
    options.faults = serial::parseFaults("slow=250,drop=4");
    BoardSimulator simulator(line, clock, options);
    line.feed("OR\r");
    const TimePoint before = clock.now();
    simulator.poll(10ms);
    EXPECT_EQ(line.takeWritten(), "*R100\r");  // "*R1000\r\n", every 4th byte dropped
    EXPECT_GE(clock.now() - before, 250ms);
}

// ---- The driver and the simulator on a real pty ----

struct PtyCase {
    const char* faults;
    DriverOptions driver;
};

class MarkerOnPty : public ::testing::TestWithParam<PtyCase> {};

TEST_P(MarkerOnPty, DriverAndSimulatorAgree) {
    SimulatorOptions options;
    options.faults = serial::parseFaults(GetParam().faults);
    PtyBoardSimulator simulator(std::nullopt, options);
    auto board = MarkerBoard::open(simulator.devicePath(), kBaud, GetParam().driver);
    EXPECT_EQ(board->identify(), "ROSA-MARKER 1");
    board->setBrightness(Led::Middle, 140);
    EXPECT_EQ(board->turnOn(Led::Middle), (LedState{true, 140}));
    board->turnOn(Led::Front);
    EXPECT_EQ(board->turnOff(Led::Front), (LedState{false, 0}));
    const BoardState read = board->status();
    EXPECT_EQ(read[Led::Middle], (LedState{true, 140}));
    EXPECT_EQ(read, simulator.state());
}

DriverOptions withTimeout(std::chrono::milliseconds timeout) {
    DriverOptions options;
    options.replyTimeout = timeout;
    return options;
}

INSTANTIATE_TEST_SUITE_P(Faults, MarkerOnPty,
                         ::testing::Values(PtyCase{"", {}}, PtyCase{"junk", {}},
                                           PtyCase{"split", {}},
                                           PtyCase{"slow=150", withTimeout(400ms)},
                                           PtyCase{"drop=60", {}}));

TEST(MarkerOnPty, TheLinesPaceShowsInTheRoundTrip) {
    PtyBoardSimulator simulator;
    auto board = MarkerBoard::open(simulator.devicePath());
    const auto start = std::chrono::steady_clock::now();
    board->status();
    const auto took = std::chrono::steady_clock::now() - start;
    EXPECT_GE(took, kByteTime * 21);  // never faster than the wire
}

TEST(MarkerOnPty, ANoisyLineEndsInAClearError) {
    SimulatorOptions options;
    options.faults = serial::parseFaults("drop=3");
    PtyBoardSimulator simulator(std::nullopt, options);
    auto board = MarkerBoard::open(simulator.devicePath(), kBaud, withTimeout(100ms));
    try {
        board->status();
        FAIL();
    } catch (const NoReply& error) {
        EXPECT_NE(std::string(error.what()).find(simulator.devicePath()), std::string::npos)
            << error.what();
    }
}

}  // namespace
}  // namespace rosa::marker
