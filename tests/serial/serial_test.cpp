// The byte-stream transport over real pseudo-terminals.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "rosa/core/clock.h"
#include "rosa/serial/byte_stream.h"
#include "rosa/serial/fault_stream.h"
#include "rosa/serial/faults.h"
#include "rosa/serial/pty.h"
#include "rosa/serial/scripted_stream.h"
#include "rosa/testing/paths.h"

namespace rosa::serial {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

// Reads until `want` bytes came or the deadline passed.
std::string readAtLeast(ByteStream& s, std::size_t want,
                        std::chrono::milliseconds deadline = 2000ms) {
    std::string got;
    const auto end = std::chrono::steady_clock::now() + deadline;
    while (got.size() < want && std::chrono::steady_clock::now() < end)
        got += s.read(want - got.size(), 50ms);
    return got;
}

TEST(SerialSettings, DescribesThemselves) {
    EXPECT_EQ(ptuSerialSettings().toString(), "9600 8N1, no flow control");
    EXPECT_EQ(markerSerialSettings().toString(), "2400 8N1, no flow control");
}

TEST(Pty, BytesFlowBothWaysThroughTheSymlink) {
    testing::TempDir dir;
    PtyPair pty(dir.path() / "ptu");
    EXPECT_TRUE(std::filesystem::is_symlink(dir.path() / "ptu"));
    EXPECT_EQ(pty.devicePath(), (dir.path() / "ptu").string());
    auto port = openSerialPort(pty.devicePath(), ptuSerialSettings());
    EXPECT_THAT(port->description(), HasSubstr("9600 8N1"));
    port->write("PP\r");
    EXPECT_EQ(readAtLeast(pty.master(), 3), "PP\r");
    pty.master().write("* 22\r\n");
    EXPECT_EQ(readAtLeast(*port, 6), "* 22\r\n");
}

TEST(Pty, RawModeKeepsEveryByte) {
    PtyPair pty;
    auto port = openSerialPort(pty.devicePath(), ptuSerialSettings());
    std::string all;
    for (int c = 0; c < 256; ++c)
        all.push_back(static_cast<char>(c));
    pty.master().write(all);
    EXPECT_EQ(readAtLeast(*port, all.size()), all);
}

TEST(Pty, AnEmptyReadIsATimeOut) {
    PtyPair pty;
    auto port = openSerialPort(pty.devicePath(), ptuSerialSettings());
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(port->read(10, 100ms), "");
    EXPECT_GE(std::chrono::steady_clock::now() - start, 90ms);
}

TEST(Pty, MasterWithoutSlaveTimesOutAndServesTheNextDriver) {
    PtyPair pty;
    EXPECT_EQ(pty.master().read(10, 50ms), "");  // nobody opened the slave yet: EIO is "no data"
    {
        auto port = openSerialPort(pty.devicePath(), ptuSerialSettings());
        port->write("A");
        EXPECT_EQ(readAtLeast(pty.master(), 1), "A");
    }
    EXPECT_EQ(pty.master().read(10, 50ms), "");  // the driver went away: still not an error
    pty.master().write("lost\r\n");              // writing to nobody is not an error either
    auto again = openSerialPort(pty.devicePath(), ptuSerialSettings());
    again->write("B");
    EXPECT_EQ(readAtLeast(pty.master(), 1), "B");
}

TEST(Pty, DriverSeesLinkLostWhenTheSimulatorGoes) {
    auto pty = std::make_unique<PtyPair>();
    auto port = openSerialPort(pty->devicePath(), ptuSerialSettings());
    pty.reset();
    EXPECT_THROW(
        {
            for (int i = 0; i < 20; ++i)
                port->read(10, 50ms);
        },
        LinkLostError);
}

TEST(Pty, ReplacesAStaleLinkButNeverAFile) {
    testing::TempDir dir;
    const auto link = dir.path() / "ptu";
    std::filesystem::create_symlink("/dev/pts/does-not-exist", link);
    {
        PtyPair pty(link);
        EXPECT_EQ(std::filesystem::read_symlink(link).string(), pty.slavePath());
    }
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));  // cleaned up

    const auto file = dir.path() / "precious";
    std::ofstream(file) << "keep me";
    EXPECT_THROW(PtyPair{file}, OpenError);
    std::ifstream in(file);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "keep me");
}

TEST(OpenSerialPort, NamesThePathThatFailed) {
    try {
        openSerialPort("/dev/rosa-no-such-port", ptuSerialSettings());
        FAIL() << "opened a port that does not exist";
    } catch (const OpenError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/dev/rosa-no-such-port"));
    }
    testing::TempDir dir;
    std::ofstream(dir.path() / "plain") << "x";
    EXPECT_THROW(openSerialPort((dir.path() / "plain").string(), ptuSerialSettings()), OpenError);
}

TEST(ListSerialPorts, GivesPathsUnderDev) {
    for (const auto& port : listSerialPorts())
        EXPECT_THAT(port.path, ::testing::StartsWith("/dev/"));
}

TEST(ScriptedStream, RecordsWritesAndAnswersThroughTheResponder) {
    ScriptedStream s;
    s.setResponder(
        [](std::string_view w) { return w == "PP " ? std::string("* 5\r\n") : std::string(); });
    s.write("PP ");
    EXPECT_EQ(s.read(100, 10ms), "* 5\r\n");
    EXPECT_EQ(s.read(100, 10ms), "");
    s.feed("abc");
    EXPECT_EQ(s.read(2, 10ms), "ab");
    s.discardInput();
    EXPECT_EQ(s.read(2, 10ms), "");
    EXPECT_EQ(s.takeWritten(), "PP ");
    EXPECT_EQ(s.written(), "");
    s.failLink();
    EXPECT_THROW(s.read(1, 10ms), LinkLostError);
    EXPECT_THROW(s.write("x"), LinkLostError);
}

TEST(ScriptedStream, ReadWaitsForBytesFedFromAnotherThread) {
    ScriptedStream s;
    std::thread feeder([&] { s.feed("late"); });
    EXPECT_EQ(readAtLeast(s, 4), "late");
    feeder.join();
}

TEST(ParseFaults, AcceptsTheFourFaults) {
    const FaultPlan plan = parseFaults("junk, slow=250,split,drop=7");
    EXPECT_FALSE(plan.junkAtStart.empty());
    EXPECT_EQ(plan.slowReply, 250ms);
    EXPECT_TRUE(plan.splitReply);
    EXPECT_EQ(plan.dropByteEvery, 7);
    const FaultPlan none = parseFaults("");
    EXPECT_TRUE(none.junkAtStart.empty());
    EXPECT_EQ(none.dropByteEvery, 0);
}

TEST(ParseFaults, NamesWhatIsWrong) {
    auto message = [](const std::string& spec) {
        try {
            parseFaults(spec);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_THAT(message("junk,noise"), HasSubstr("noise"));
    EXPECT_THAT(message("slow=fast"), HasSubstr("fast"));
    EXPECT_THAT(message("drop=0"), HasSubstr("drop"));
    EXPECT_THAT(message("split=3"), HasSubstr("split=3"));
}

TEST(FaultStream, JunkComesOnceBeforeTheFirstByte) {
    ScriptedStream wire;
    ManualClock clock;
    FaultPlan plan;
    plan.junkAtStart = "JUNK";
    FaultStream faults(wire, plan, clock);
    faults.writeImmediate("P");
    faults.write("* 1\r\n");
    EXPECT_EQ(wire.written(), "JUNKP* 1\r\n");
    faults.rearmJunk();
    faults.write("*");
    EXPECT_EQ(wire.written(), "JUNKP* 1\r\nJUNK*");
}

TEST(FaultStream, SlowAndSplitRepliesTakeClockTime) {
    ScriptedStream wire;
    ManualClock clock;
    FaultPlan plan;
    plan.slowReply = 300ms;
    plan.splitReply = true;
    FaultStream faults(wire, plan, clock);
    const auto start = clock.now();
    faults.write("* 1000\r\n");
    EXPECT_EQ(wire.written(), "* 1000\r\n");
    EXPECT_GE(clock.now() - start, 300ms + 50ms);  // the delay and the pause between halves
    const auto before = clock.now();
    faults.writeImmediate("!P");  // asynchronous bytes are not delayed
    EXPECT_EQ(clock.now(), before);
}

TEST(FaultStream, DropsEveryNthByte) {
    ScriptedStream wire;
    ManualClock clock;
    FaultPlan plan;
    plan.dropByteEvery = 3;
    FaultStream faults(wire, plan, clock);
    faults.write("abcdefg");
    EXPECT_EQ(wire.written(), "abdeg");
}

}  // namespace
}  // namespace rosa::serial
