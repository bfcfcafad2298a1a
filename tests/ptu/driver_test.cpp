// The real driver against the simulator over a real pty.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <map>
#include <optional>
#include <thread>
#include <vector>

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

namespace rosa::ptu {
namespace {

// A unit that reports what a test tells it to, on a real pty: terse replies to every query
// the driver makes at start-up, `PP<n>`/`TP<n>` taken (and counted), `A` answered or not.
// The adversarial peer for the start-up values (the simulator reports only sane ones).
class ScriptedUnit {
  public:
    explicit ScriptedUnit(std::map<std::string, std::string> replies)
        : replies_(std::move(replies)), thread_([this] { serve(); }) {}
    ~ScriptedUnit() {
        done_ = true;
        thread_.join();
    }
    std::string devicePath() const { return pty_.devicePath(); }
    int movesReceived() const { return moves_; }

  private:
    void serve() {
        std::string pending;
        while (!done_) {
            pending += pty_.master().read(256, 20ms);
            std::size_t end;
            while ((end = pending.find_first_of(" \r\n")) != std::string::npos) {
                std::string command = pending.substr(0, end);
                pending.erase(0, end + 1);
                if (command.empty())
                    continue;
                for (char& c : command)
                    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
                const auto reply = answer(command);
                if (reply)
                    pty_.master().write(*reply + "\r\n");
            }
        }
    }
    std::optional<std::string> answer(const std::string& command) {
        if (auto it = replies_.find(command); it != replies_.end())
            return it->second.empty() ? std::nullopt : std::optional<std::string>(it->second);
        if ((command.rfind("PP", 0) == 0 || command.rfind("TP", 0) == 0) && command.size() > 2) {
            ++moves_;
            return "*";
        }
        if (command == "ED" || command == "FT" || command == "CI")
            return "*";
        return "! Illegal command";
    }

    std::map<std::string, std::string> replies_;
    serial::PtyPair pty_;
    std::atomic<bool> done_{false};
    std::atomic<int> moves_{0};
    std::thread thread_;
};

// What a PTU-46-70 reports at start-up (factory settings), terse.
std::map<std::string, std::string> factoryReplies() {
    std::map<std::string, std::string> r;
    for (const char* axis : {"P", "T"}) {
        const std::string a(axis);
        r[a + "R"] = "* 46.2857";
        r[a + "N"] = a == "P" ? "* -12440" : "* -3500";
        r[a + "X"] = a == "P" ? "* 12440" : "* 2333";
        r[a + "S"] = "* 1000";
        r[a + "A"] = "* 2000";
        r[a + "B"] = "* 1000";
        r[a + "U"] = "* 2902";
        r[a + "L"] = "* 31";
        r[a + "P"] = "* 0";
        r[a + "O"] = "* 0";
    }
    r["L"] = "* Limit bounds are ENABLED (soft limits enabled)";
    r["C"] = "* Speed control mode is INDEPENDENT";
    r["V"] = "* Pan-Tilt Controller v1.09.0b, (C)1999 Directed Perception";
    r["A"] = "*";
    return r;
}

void expectRefusedAtStartUp(std::map<std::string, std::string> replies,
                            const std::vector<std::string>& words) {
    ScriptedUnit unit(std::move(replies));
    DriverOptions options;
    options.replyTimeout = 500ms;
    Driver driver(
        [&] { return serial::openSerialPort(unit.devicePath(), serial::ptuSerialSettings()); },
        options);
    try {
        driver.connect();
        ADD_FAILURE() << "start-up accepted the values";
    } catch (const ProtocolError& e) {
        for (const auto& w : words)
            EXPECT_THAT(e.what(), HasSubstr(w));
    }
    EXPECT_FALSE(driver.isConnected());
    // A move after that connects again, is refused again, and sends nothing.
    EXPECT_THROW(driver.moveTo(30.0, std::nullopt), PtuError);
    EXPECT_EQ(unit.movesReceived(), 0);
}

TEST(PtuDriver, EveryStartUpValueIsRangeCheckedAndSaysWhatWasWrong) {
    // The factory values pass, and a move is sent.
    {
        ScriptedUnit unit(factoryReplies());
        auto driver = driverFor(unit.devicePath());
        driver->moveTo(30.0, std::nullopt);
        EXPECT_EQ(unit.movesReceived(), 1);
    }
    auto r = factoryReplies();
    r["PA"] = "* 0";  // with no reply to A, the old wait was about 26 minutes
    expectRefusedAtStartUp(r, {"an acceleration 'PA' of 0", "50…200000 positions/s²"});
    r = factoryReplies();
    r["PN"] = "* -1000000000";
    expectRefusedAtStartUp(r, {"a minimum position 'PN' of -1000000000"});
    r = factoryReplies();
    r["TX"] = "* 1000000000";
    expectRefusedAtStartUp(r, {"a maximum position 'TX' of 1000000000"});
    r = factoryReplies();
    r["PR"] = "* 1e308";  // turned 30 degrees into PP0, then "arrived at pan 0.000"
    expectRefusedAtStartUp(r, {"a resolution 'PR' of 1e+308", "10…400 arc-seconds"});
    r = factoryReplies();
    r["TS"] = "* 0";
    expectRefusedAtStartUp(r, {"a speed 'TS' of 0"});
    r = factoryReplies();
    r["PS"] = "* 5000";  // above its own upper bound
    expectRefusedAtStartUp(r, {"bounds it reported, 31…2902"});
    // Nor can an operator's raw command set what the next start-up would refuse.
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto driver = driverFor(sim.devicePath());
    const long served = sim.state().commandsServed;
    EXPECT_THROW(driver->raw("PA0"), LimitError);
    EXPECT_THROW(driver->raw("TS0"), LimitError);
    EXPECT_EQ(sim.state().commandsServed, served);
    EXPECT_EQ(driver->raw("PA3000"), "*");
}

TEST(PtuDriver, EveryWaitIsCapped) {
    // Factory values: the whole range (24880 positions) at 1000/s, ramps at 2000/s², x1.5, +3 s.
    {
        ScriptedUnit unit(factoryReplies());
        auto driver = driverFor(unit.devicePath());
        EXPECT_NEAR(static_cast<double>(driver->awaitBound().count()), (24.88 + 1.0) * 1500 + 3000,
                    1.0);
        EXPECT_EQ(driver->awaitBound(10h), kMaxAwait);  // asked for: capped too
    }
    // The slowest values that pass their checks: capped at kMaxAwait, not 12 hours.
    auto r = factoryReplies();
    r["PS"] = "* 1";
    r["PL"] = "* 1";
    r["PA"] = "* 50";
    ScriptedUnit unit(r);
    auto driver = driverFor(unit.devicePath());
    EXPECT_EQ(driver->awaitBound(), kMaxAwait);
}

TEST(PtuDriver, APositionBeyondTheUnitsReachIsRefusedNotUsed) {
    auto r = factoryReplies();
    r["PP"] = "* 99999999";
    ScriptedUnit unit(r);
    auto driver = driverFor(unit.devicePath());
    try {
        driver->position();
        ADD_FAILURE() << "a pan position of 99999999 was used";
    } catch (const ProtocolError& e) {
        EXPECT_THAT(e.what(), HasSubstr("pan position"));
    }
    r["PP"] = "* 1e300";
    ScriptedUnit worse(r);
    auto second = driverFor(worse.devicePath());
    EXPECT_THROW(second->position(), ProtocolError);
    EXPECT_THROW(second->isMoving(), ProtocolError);
}

}  // namespace
}  // namespace rosa::ptu
