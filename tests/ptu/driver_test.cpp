// The real driver against the simulator over a real pty.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "rosa/core/clock.h"
#include "rosa/ptu/driver.h"
#include "rosa/ptu/simulator.h"
#include "rosa/serial/pty.h"
#include "rosa/testing/paths.h"
#include "sim_helpers.h"

namespace rosa::ptu {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

std::unique_ptr<Driver> driverFor(const std::string& path, DriverOptions options = {}) {
    return Driver::openPort(path, options);
}

TEST(PtuDriver, StartsUpThroughEchoAndJunk) {
    ScaledClock clock(1.0);
    SimulatorConfig config;
    config.faults = serial::parseFaults("junk");
    Simulator sim(config, clock);
    ASSERT_TRUE(sim.state().echo);
    ASSERT_TRUE(sim.state().verbose);
    auto driver = driverFor(sim.devicePath());
    const auto s = sim.state();
    EXPECT_FALSE(s.echo);
    EXPECT_FALSE(s.verbose);
    const PtuInfo info = driver->info();
    EXPECT_DOUBLE_EQ(info.pan.arcsecPerPosition, 46.2857);  // read as a real, not 46
    EXPECT_DOUBLE_EQ(info.tilt.arcsecPerPosition, 46.2857);
    EXPECT_EQ(info.pan.minPosition, s.panMin);
    EXPECT_EQ(info.pan.maxPosition, s.panMax);
    EXPECT_EQ(info.tilt.minPosition, s.tiltMin);
    EXPECT_EQ(info.tilt.maxPosition, s.tiltMax);
    EXPECT_EQ(info.pan.speed, 1000);
    EXPECT_EQ(info.pan.upperSpeed, 2902);
    EXPECT_TRUE(info.softLimitsEnabled);
    EXPECT_THAT(info.firmware, HasSubstr("v1.09.0b"));
    // Suite limits (-160..160, -45..30) narrowed by what the controller measured.
    EXPECT_LE(driver->panRange().max, 160.0);
    EXPECT_NEAR(driver->panRange().max, s.panMax * 46.2857 / 3600, 1e-9);
    EXPECT_NEAR(driver->tiltRange().min, s.tiltMin * 46.2857 / 3600, 1e-9);
}

TEST(PtuDriver, WorksWithTheOtherModel) {
    ScaledClock clock(1.0);
    SimulatorConfig config;
    config.model = Model::Ptu46_17_5;
    Simulator sim(config, clock);
    auto driver = driverFor(sim.devicePath());
    EXPECT_DOUBLE_EQ(driver->info().pan.arcsecPerPosition, 185.1428);
    driver->moveTo(10.0, std::nullopt);
    EXPECT_EQ(sim.state().panTarget, 194);  // 10 / 0.051429 = 194.4 -> 194
}

TEST(PtuDriver, RoundsDegreesToTheNearestStep) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    driver->moveTo(10.0, -0.02);
    EXPECT_EQ(sim.state().panTarget, 778);  // 777.78: rounded, not truncated to 777
    EXPECT_EQ(sim.state().tiltTarget, -2);  // -1.56 -> -2
    EXPECT_EQ(driver->toPositions(Axis::Pan, 0.0064), 0);
    EXPECT_EQ(driver->toPositions(Axis::Pan, 0.0065), 1);
}

TEST(PtuDriver, ARefusedPositionNeverMovesThePtu) {
    ScaledClock clock(50.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    const long served = sim.state().commandsServed;
    // Outside the suite's limits; tilt is fine but must not be sent either.
    try {
        driver->moveTo(170.0, 10.0);
        FAIL() << "a pan of 170 degrees was accepted";
    } catch (const LimitError& e) {
        EXPECT_THAT(e.what(), HasSubstr("pan 170.00"));
        EXPECT_THAT(e.what(), HasSubstr("nothing was sent"));
    }
    EXPECT_THROW(driver->moveTo(0.0, -50.0), LimitError);
    // Inside the suite's 160 but beyond what this unit measured at reset.
    EXPECT_THROW(driver->moveTo(159.995, std::nullopt), LimitError);
    EXPECT_THROW(driver->moveTo(std::nan(""), std::nullopt), LimitError);
    EXPECT_EQ(sim.state().commandsServed, served);  // not one byte went out
    EXPECT_EQ(sim.state().panTarget, 0);
    EXPECT_EQ(sim.state().tiltTarget, 0);
    // A relative move that would end outside is refused the same way.
    driver->moveTo(150.0, std::nullopt);
    driver->awaitMotion();
    EXPECT_THROW(driver->moveBy(15.0, std::nullopt), LimitError);
    EXPECT_EQ(sim.state().panTarget, driver->toPositions(Axis::Pan, 150.0));
    // The controller's own refusal through a raw command: typed text, and nothing moves.
    const std::string reply = driver->raw("PP99999");
    EXPECT_THAT(reply, HasSubstr("! Maximum allowable Pan position is"));
    EXPECT_EQ(sim.state().panTarget, driver->toPositions(Axis::Pan, 150.0));
    EXPECT_THROW(driver->setSpeed(200.0, std::nullopt), LimitError);
    EXPECT_EQ(sim.state().panSpeed, 1000);
}

TEST(PtuDriver, AwaitReturnsOnlyWhenTheMotionHasEnded) {
    ScaledClock clock(10.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    driver->moveTo(30.0, -10.0);  // 2333 positions at 1000 pos/s: 2.33 s model time
    EXPECT_TRUE(driver->isMoving());
    const TimePoint start = clock.now();
    driver->awaitMotion();
    const double took = toSeconds(clock.now() - start);
    EXPECT_GT(took, 2.0);
    EXPECT_LT(took, 3.0);
    EXPECT_FALSE(sim.state().moving);
    const Angles at = driver->position();
    EXPECT_NEAR(at.panDeg, 30.0, 0.0065);
    EXPECT_NEAR(at.tiltDeg, -10.0, 0.0065);
    EXPECT_FALSE(driver->isMoving());
}

TEST(PtuDriver, SlavedMovesStartWithAwait) {
    ScaledClock clock(20.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    driver->setMode(ExecutionMode::Slaved);
    driver->moveTo(5.0, 5.0);
    EXPECT_FALSE(sim.state().moving);
    EXPECT_NEAR(driver->target().panDeg, 5.0, 0.0065);  // the stored target
    driver->awaitMotion();
    EXPECT_NEAR(driver->position().panDeg, 5.0, 0.0065);
    driver->setMode(ExecutionMode::Immediate);
    EXPECT_FALSE(sim.state().slaved);
}

TEST(PtuDriver, SpeedAndAccelerationInDegrees) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    driver->setSpeed(20.0, 10.0);
    EXPECT_EQ(sim.state().panSpeed, 1556);  // 20 / 0.0128571
    EXPECT_EQ(sim.state().tiltSpeed, 778);
    driver->setAcceleration(30.0, std::nullopt);
    EXPECT_EQ(driver->info().pan.acceleration, 2333);
}

TEST(PtuDriver, HaltStopsTheMotion) {
    ScaledClock clock(5.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    driver->moveTo(100.0, std::nullopt);
    ASSERT_TRUE(testing::eventually([&] { return sim.state().panPosition > 100; }));
    driver->halt();
    driver->awaitMotion(5s);
    const auto s = sim.state();
    EXPECT_FALSE(s.moving);
    EXPECT_LT(s.panPosition, driver->toPositions(Axis::Pan, 100.0));
}

TEST(PtuDriver, ResetHasItsOwnTimeOutAndRereadsTheLimits) {
    ScaledClock clock(40.0);
    SimulatorConfig config;
    config.resetSeconds = 20.0;  // 0.5 s real, longer than the 300 ms reply time-out
    Simulator sim(config, clock);
    DriverOptions options;
    options.replyTimeout = 300ms;
    auto driver = driverFor(sim.devicePath(), options);
    driver->moveTo(20.0, 5.0);
    driver->awaitMotion();
    driver->reset();
    const auto s = sim.state();
    EXPECT_EQ(s.resets, 1);
    EXPECT_NEAR(driver->position().panDeg, 0.0, 1e-9);
    EXPECT_EQ(driver->info().pan.maxPosition, s.panMax);
    EXPECT_EQ(driver->info().tilt.minPosition, s.tiltMin);

    options.resetTimeout = 100ms;
    auto impatient = driverFor(sim.devicePath(), options);
    EXPECT_THROW(impatient->reset(), TimeoutError);
}

TEST(PtuDriver, IgnoresStrayBangPInFrontOfReplies) {
    ScaledClock clock(50.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    sim.injectAsync("!P");
    driver->moveTo(1.0, std::nullopt);
    driver->awaitMotion();
    sim.injectAsync("!T!P");
    EXPECT_NEAR(driver->position().panDeg, 1.0, 0.0065);
    // A real stop hit: limits off, a raw target past the hardware stop.
    driver->setSoftLimits(false);
    EXPECT_EQ(driver->raw("PS2900"), "*");
    EXPECT_EQ(driver->raw("PP13000"), "*");
    ASSERT_TRUE(testing::eventually([&] { return !sim.state().moving; }, 5000ms));
    EXPECT_NEAR(driver->position().panDeg, geometryFor(Model::Ptu46_70).panStopMax * 46.2857 / 3600,
                1e-6);
    driver->setSoftLimits(true);
}

TEST(PtuDriver, ToleratesSlowAndSplitReplies) {
    ScaledClock clock(10.0);
    SimulatorConfig config;
    config.faults = serial::parseFaults("slow=400,split");  // 40 ms real per reply
    Simulator sim(config, clock);
    auto driver = driverFor(sim.devicePath());
    driver->moveTo(-3.0, 2.0);
    driver->awaitMotion();
    EXPECT_NEAR(driver->position().panDeg, -3.0, 0.0065);
}

TEST(PtuDriver, ADroppedByteGivesATypedErrorNotAHang) {
    ScaledClock clock(10.0);
    SimulatorConfig config;
    config.faults = serial::parseFaults("drop=5");
    Simulator sim(config, clock);
    DriverOptions options;
    options.replyTimeout = 300ms;
    const auto start = std::chrono::steady_clock::now();
    EXPECT_THROW(driverFor(sim.devicePath(), options), PtuError);
    EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

TEST(PtuDriver, SaysWhenNothingAnswers) {
    serial::PtyPair silent;  // a port with nothing behind it
    DriverOptions options;
    options.replyTimeout = 300ms;
    try {
        driverFor(silent.devicePath(), options);
        FAIL() << "connected to nothing";
    } catch (const TimeoutError& e) {
        EXPECT_THAT(e.what(), HasSubstr("no answer at all"));
        EXPECT_THAT(e.what(), HasSubstr("9600 8N1"));
    }
}

TEST(PtuDriver, SaysWhenGarbageAnswers) {
    serial::PtyPair noisy;
    std::atomic<bool> done{false};
    std::thread wrongBaud([&] {  // what a 9600 reader sees from a unit at 19200: noise
        while (!done) {
            if (!noisy.master().read(64, 20ms).empty())
                noisy.master().write("\x80\xf8\x1e\xe0\xfe\x86");
        }
    });
    DriverOptions options;
    options.replyTimeout = 400ms;
    try {
        driverFor(noisy.devicePath(), options);
        ADD_FAILURE() << "accepted noise as a PTU";
    } catch (const ProtocolError& e) {
        EXPECT_THAT(e.what(), HasSubstr("garbage"));
        EXPECT_THAT(e.what(), HasSubstr("wrong baud rate"));
    }
    done = true;
    wrongBaud.join();
}

TEST(PtuDriver, RecoversWhenTheDeviceVanishesAndComesBack) {
    rosa::testing::TempDir dir;
    const auto link = dir.path() / "ptu";
    ScaledClock clock(20.0);
    auto sim = std::make_unique<Simulator>(SimulatorConfig{}, clock, link);
    auto driver = driverFor(link.string());
    driver->moveTo(12.0, std::nullopt);
    driver->awaitMotion();

    sim.reset();  // unplugged
    EXPECT_THROW(driver->position(), LinkLostError);
    EXPECT_FALSE(driver->isConnected());
    EXPECT_THROW(driver->position(), LinkLostError);  // still gone: a clear error, no hang

    sim =
        std::make_unique<Simulator>(SimulatorConfig{}, clock, link);  // power-cycled: echo on again
    const Angles back = driver->position();
    EXPECT_TRUE(driver->isConnected());
    EXPECT_NEAR(back.panDeg, 0.0, 1e-9);  // a fresh controller starts at home
    EXPECT_FALSE(sim->state().echo);
    driver->moveTo(-4.0, std::nullopt);
    driver->awaitMotion();
    EXPECT_NEAR(driver->position().panDeg, -4.0, 0.0065);
}

TEST(PtuDriver, RawCommandsKeepTheDriverInStep) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    EXPECT_EQ(driver->raw("PR"), "* 46.2857");
    EXPECT_EQ(driver->raw("xyz"), "! Illegal command");
    EXPECT_EQ(driver->raw("EE"), "*");  // the operator turns echo back on
    EXPECT_EQ(driver->raw("FV"), "*");
    EXPECT_EQ(driver->raw("PP"), "* Current Pan position is 0");
    EXPECT_NEAR(driver->position().tiltDeg, 0.0, 1e-9);  // the driver still reads replies
    EXPECT_THROW(driver->raw("PP TP"), PtuError);
}

// Issue 11: a unit left in pure velocity mode by another program is put back into
// independent mode at start-up, and the driver never enters velocity mode itself: an axis
// running at a speed would stop only at the controller's limits, not at the suite's.
TEST(PtuDriver, SpeedControlModeIndependentAndVelocityModeRefused) {
    ScaledClock clock(20.0);
    Simulator sim({}, clock);
    {
        auto other = serial::openSerialPort(sim.devicePath(), serial::ptuSerialSettings());
        other->write("CV ");
        testing::readUntil(*other, "*\r\n");
    }
    ASSERT_TRUE(sim.state().velocityMode);
    auto driver = driverFor(sim.devicePath());
    EXPECT_FALSE(sim.state().velocityMode);
    EXPECT_EQ(driver->info().speedMode, SpeedMode::Independent);
    EXPECT_EQ(driver->raw("C"), "* Speed control mode is INDEPENDENT");
    EXPECT_THROW(driver->raw("CV"), LimitError);
    EXPECT_THROW(driver->raw("cv"), LimitError);
    EXPECT_FALSE(sim.state().velocityMode);  // nothing was sent
    driver->moveTo(5.0, -2.0);
    const Angles at = driver->awaitArrival();
    EXPECT_NEAR(at.panDeg, 5.0, 0.0065);
    EXPECT_NEAR(at.tiltDeg, -2.0, 0.0065);
}

// A move stopped short (a halt from elsewhere) is not an arrival.
TEST(PtuDriver, AwaitArrivalRefusesAMoveThatStoppedShort) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    driver->moveTo(100.0, std::nullopt);
    ASSERT_TRUE(testing::eventually([&] { return sim.state().panPosition > 500; }));
    {
        auto other = serial::openSerialPort(sim.devicePath(), serial::ptuSerialSettings());
        other->write("H ");
    }
    try {
        driver->awaitArrival();
        ADD_FAILURE() << "a halted move counted as arrived";
    } catch (const PtuError& e) {
        EXPECT_THAT(e.what(), HasSubstr("that was commanded"));
        EXPECT_THAT(e.what(), HasSubstr("may be moving"));
    }
    EXPECT_LT(sim.state().panPosition, driver->toPositions(Axis::Pan, 100.0));
}

}  // namespace
}  // namespace rosa::ptu
