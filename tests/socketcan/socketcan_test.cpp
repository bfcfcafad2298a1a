// The SocketCAN track drive run for real, over a fake bus: a socketpair(AF_UNIX,
// SOCK_SEQPACKET) with the two motor controllers played on its far end
// (fake_controllers.h), and over a vcan interface when the kernel has one.
#include <gtest/gtest.h>

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "fake_controllers.h"
#include "rosa/mobility/engine.h"
#include "rosa/mobility/socketcan_track_drive.h"

namespace rosa::mobility {
namespace {

using namespace std::chrono_literals;
using testing::FakeMotorControllers;
using Received = FakeMotorControllers::Received;

constexpr auto kTick = 20ms;

SocketCanConfig busConfig() {
    SocketCanConfig config;
    config.interface = "fake0";
    config.counts_per_mm = FakeMotorControllers::kCountsPerMm;
    return config;
}

std::size_t speedCommands(const std::vector<Received>& frames) {
    std::size_t n = 0;
    for (const Received& r : frames)
        n += std::holds_alternative<can::SpeedCommand>(r.decoded);
    return n;
}

std::string stateOf(const MobilityEngine& engine) {
    return toString(engine.status().state);
}

// The drive's tick: command, let the replies arrive, read them.
struct FakeBus {
    ManualClock clock;
    int ends[2] = {-1, -1};
    std::unique_ptr<FakeMotorControllers> controllers;
    std::unique_ptr<SocketCanTrackDrive> drive;

    FakeBus() {
        if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, ends) != 0)
            throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
        controllers = std::make_unique<FakeMotorControllers>(ends[1]);
        drive = std::make_unique<SocketCanTrackDrive>(clock, busConfig(), ends[0]);
    }
    // Waits until the drive has read `left` and `right` counts (or the deadline).
    bool readsCounts(std::int64_t left, std::int64_t right) {
        const auto deadline = std::chrono::steady_clock::now() + 5s;
        while (std::chrono::steady_clock::now() < deadline) {
            const EncoderReading reading = drive->readEncoders();
            if (reading.left_counts == left && reading.right_counts == right)
                return true;
            std::this_thread::sleep_for(1ms);
        }
        return false;
    }
    // The first statuses: the drive counts from them.
    void baseline() {
        controllers->sendStatus(can::Node::Left);
        controllers->sendStatus(can::Node::Right);
        (void)drive->readEncoders();
    }
    // One command period: both commands out and taken (the fake queues its replies before
    // it records a command), the replies read at this instant, then the clock moves on.
    void tick(TrackSpeeds belt) {
        const std::size_t before = speedCommands(controllers->received());
        drive->setBeltSpeeds(belt);
        ASSERT_TRUE(controllers->waitFor(
            [&](const std::vector<Received>& r) { return speedCommands(r) == before + 2; }));
        (void)drive->readEncoders();
        clock.advance(kTick);
    }
};

TEST(SocketCanTrackDrive, CommandsGoOutByteForByteInTheDocumentedFrames) {
    FakeBus bus;
    bus.drive->setBeltSpeeds({250.0, -123.4});
    ASSERT_TRUE(bus.controllers->waitFor([](auto& r) { return r.size() == 2; }));
    const auto frames = bus.controllers->received();
    // docs/can-frames.md: 0x100 + node, int16 speed in 0.1 mm/s, sequence, enable.
    EXPECT_EQ(can::toString(frames[0].frame), "101#09C40101");
    EXPECT_EQ(can::toString(frames[1].frame), "102#FB2E0101");
    bus.drive->stop();  // brake and hold: enable clear, next sequence
    ASSERT_TRUE(bus.controllers->waitFor([](auto& r) { return r.size() == 4; }));
    EXPECT_EQ(can::toString(bus.controllers->received()[2].frame), "101#00000200");
    EXPECT_EQ(can::toString(bus.controllers->received()[3].frame), "102#00000200");
    EXPECT_EQ(bus.drive->info().description, "SocketCAN motor controllers on fake0");
}

TEST(SocketCanTrackDrive, RepliesAreReadAsEncoderCountsUnwrappedAcrossTheCounterLimit) {
    FakeBus bus;
    // The left counter is about to wrap; the right one runs backwards through zero.
    bus.controllers->setCounts(can::Node::Left, 0x7FFFFF00);
    bus.controllers->setCounts(can::Node::Right, 100);
    bus.baseline();
    for (int i = 0; i < 10; ++i)
        bus.tick({300.0, -300.0});  // 300 mm/s * 20 counts/mm * 20 ms = 120 counts a tick
    ASSERT_TRUE(bus.readsCounts(1200, -1200)) << bus.drive->readEncoders().left_counts;
    EXPECT_LT(bus.controllers->counts(can::Node::Left), 0);  // it did wrap on the wire
    EXPECT_EQ(bus.drive->fault(), "");
    EXPECT_EQ(bus.drive->malformedFrames(), 0u);
}

TEST(SocketCanTrackDrive, ASilentBusIsAFaultWithinTheStatusTimeout) {
    FakeBus bus;
    bus.tick({100.0, 100.0});  // statuses read at t = 0
    EXPECT_EQ(bus.drive->fault(), "");
    bus.controllers->setSilent(true);
    // Up to 100 ms without a status is within the limit (t = 40 ... 100 ms) ...
    for (int i = 0; i < 4; ++i) {
        bus.tick({100.0, 100.0});
        EXPECT_EQ(bus.drive->fault(), "") << "tick " << i;
    }
    // ... 120 ms is not.
    bus.tick({100.0, 100.0});
    EXPECT_EQ(bus.drive->fault(), "no status from the left motor controller");
    // The controllers answer again: the fault clears with their status.
    bus.controllers->setSilent(false);
    bus.tick({0.0, 0.0});
    EXPECT_EQ(bus.drive->fault(), "");
}

TEST(SocketCanTrackDrive, TheEngineStopsTheTracksWhenTheBusGoesSilent) {
    FakeBus bus;
    bus.baseline();
    MobilityEngine engine(*bus.drive, bus.clock, EngineConfig{});
    ASSERT_TRUE(engine.activate().ok);
    DriveCommand command;
    command.mode = DriveMode::Basic;
    command.left_mm_s = command.right_mm_s = 100.0;
    ASSERT_TRUE(engine.drive(command, 1).ok);
    // One engine tick, and the controllers have taken its two commands (so their replies
    // wait for the next tick's read).
    const auto engineTick = [&] {
        const std::size_t before = speedCommands(bus.controllers->received());
        bus.clock.advance(kTick);
        engine.keepAlive();
        engine.tick();
        ASSERT_TRUE(bus.controllers->waitFor(
            [&](const std::vector<Received>& r) { return speedCommands(r) >= before + 2; }));
    };
    for (int i = 0; i < 10; ++i)
        engineTick();
    const auto moving = bus.controllers->received();
    ASSERT_FALSE(moving.empty());
    const auto* last = std::get_if<can::SpeedCommand>(&moving.back().decoded);
    ASSERT_NE(last, nullptr);
    EXPECT_TRUE(last->enable);
    EXPECT_GT(last->speed_mm_s, 0.0);
    EXPECT_EQ(stateOf(engine), "moving");

    bus.controllers->setSilent(true);
    for (int i = 0; i < 10 && stateOf(engine) != "fault"; ++i)
        engineTick();
    EXPECT_EQ(stateOf(engine), "fault");
    EXPECT_NE(engine.status().fault.find("no status from the left motor controller"),
              std::string::npos)
        << engine.status().fault;
    // Fail closed: the last the controllers are told is brake and hold, both tracks.
    const auto lastTwoBrake = [](const std::vector<Received>& frames) {
        if (frames.size() < 2)
            return false;
        for (auto it = frames.rbegin(); it != frames.rbegin() + 2; ++it) {
            const auto* stop = std::get_if<can::SpeedCommand>(&it->decoded);
            if (!stop || stop->enable || stop->speed_mm_s != 0.0)
                return false;
        }
        return true;
    };
    EXPECT_TRUE(bus.controllers->waitFor(lastTwoBrake));
}

TEST(SocketCanTrackDrive, ClosingSendsTheShutdownEmergencyStop) {
    FakeBus bus;
    bus.drive.reset();
    ASSERT_TRUE(bus.controllers->waitFor([](auto& r) { return !r.empty(); }));
    const auto frames = bus.controllers->received();
    EXPECT_EQ(can::toString(frames.back().frame), "010#04");  // reason 4: shutdown
}

TEST(SocketCanTrackDrive, MalformedFramesAreCountedAndIgnored) {
    FakeBus bus;
    bus.baseline();
    const char shortRecord[5] = {1, 2, 3, 4, 5};
    bus.controllers->sendRecord(shortRecord, sizeof shortRecord);                   // not a frame
    bus.controllers->sendFrame(0x181, 7, {0, 0, 0, 1, 0, 0, 1});                    // DLC 7
    bus.controllers->sendFrame(0x183, 8, {0, 0, 0, 1, 0, 0, 1, 0});                 // node 3
    bus.controllers->sendFrame(0x555, 2, {1, 2});                                   // unknown id
    bus.controllers->sendFrame(0x181 | CAN_EFF_FLAG, 8, {0, 0, 9, 9, 0, 0, 1, 0});  // ext.
    bus.controllers->sendFrame(0x101, 4, {0, 10, 1, 0x80});  // a command with reserved bits
    bus.tick({100.0, 100.0});  // and then the controllers' good replies
    ASSERT_TRUE(bus.readsCounts(40, 40));
    EXPECT_EQ(bus.drive->malformedFrames(), 6u);
    EXPECT_NE(bus.drive->lastMalformedFrame().find("reserved flag bits"), std::string::npos)
        << bus.drive->lastMalformedFrame();
    EXPECT_EQ(bus.drive->fault(), "");  // no fault: another node's garbage must not stop us
}

TEST(SocketCanTrackDrive, ControllerFaultFlagsAreFaults) {
    FakeBus bus;
    bus.baseline();
    bus.controllers->setFlags(can::Node::Right, can::kStatusOverCurrent);
    bus.tick({50.0, 50.0});
    ASSERT_TRUE(bus.readsCounts(20, 20));
    EXPECT_EQ(bus.drive->fault(), "right motor controller reports over-current");
    bus.controllers->setFlags(can::Node::Right, can::kStatusEncoderFault);
    bus.tick({50.0, 50.0});
    ASSERT_TRUE(bus.readsCounts(40, 40));
    EXPECT_EQ(bus.drive->fault(), "right motor controller reports an encoder fault");
}

TEST(SocketCanTrackDrive, ABusWhoseFarEndIsGoneIsAFaultNotACrash) {
    FakeBus bus;
    bus.controllers->closeBus();
    (void)bus.drive->readEncoders();
    EXPECT_EQ(bus.drive->fault(), "CAN bus fake0 closed");
    bus.drive->setBeltSpeeds({10.0, 10.0});  // no exception, no SIGPIPE
    EXPECT_NE(bus.drive->fault().find("CAN write on fake0"), std::string::npos)
        << bus.drive->fault();
}

TEST(SocketCanTrackDrive, AMissingInterfaceIsAnErrorNamingIt) {
    ManualClock clock;
    SocketCanConfig config;
    config.interface = "nosuchcan9";
    try {
        SocketCanTrackDrive drive(clock, config);
        FAIL() << "opened a CAN interface that does not exist";
    } catch (const std::runtime_error& error) {
        const std::string what = error.what();
        // Without CAN in the kernel the socket itself fails; with it, the interface does.
        EXPECT_TRUE(what.find("nosuchcan9") != std::string::npos ||
                    what.find("cannot open a CAN socket") != std::string::npos)
            << what;
    }
    EXPECT_THROW(SocketCanTrackDrive(clock, busConfig(), -1), std::invalid_argument);
}

// The same exchange over the kernel's CAN stack: a raw socket on a vcan interface
// (ROSA_TEST_VCAN, default vcan0) plays the controllers.
TEST(SocketCanTrackDrive, OverVcanWhenTheKernelHasIt) {
    const char* env = std::getenv("ROSA_TEST_VCAN");
    const std::string interface = env && *env ? env : "vcan0";
    const int peer = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (peer < 0) {
        GTEST_SKIP() << "no SocketCAN in this kernel (" << std::strerror(errno)
                     << "); to run: modprobe vcan && ip link add dev "
                     << interface << " type vcan && ip link set up " << interface;
    }
    ifreq request{};
    std::strncpy(request.ifr_name, interface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(peer, SIOCGIFINDEX, &request) < 0) {
        const std::string reason = std::strerror(errno);
        ::close(peer);
        GTEST_SKIP() << "no CAN interface " << interface << " (" << reason
                     << "); to run: ip link add dev " << interface << " type vcan && ip link "
                     << "set up " << interface << " (or set ROSA_TEST_VCAN)";
    }
    sockaddr_can address{};
    address.can_family = AF_CAN;
    address.can_ifindex = request.ifr_ifindex;
    ASSERT_EQ(::bind(peer, reinterpret_cast<sockaddr*>(&address), sizeof address), 0)
        << std::strerror(errno);
    FakeMotorControllers controllers(peer);
    ManualClock clock;
    SocketCanConfig config = busConfig();
    config.interface = interface;
    SocketCanTrackDrive drive(clock, config);
    drive.setBeltSpeeds({100.0, 100.0});
    ASSERT_TRUE(controllers.waitFor([](auto& r) { return speedCommands(r) == 2; }));
    drive.setBeltSpeeds({100.0, 100.0});
    ASSERT_TRUE(controllers.waitFor([](auto& r) { return speedCommands(r) == 4; }));
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (drive.readEncoders().left_counts != 40 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(1ms);
    EXPECT_EQ(drive.readEncoders().left_counts, 40);
    EXPECT_EQ(drive.fault(), "");
}

}  // namespace
}  // namespace rosa::mobility
