// The simulator at the wire, over a real pty: what a terminal program would see.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rosa/core/clock.h"
#include "rosa/ptu/protocol.h"
#include "rosa/ptu/simulator.h"
#include "rosa/serial/byte_stream.h"
#include "sim_helpers.h"

namespace rosa::ptu {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
using testing::readUntil;

std::unique_ptr<serial::ByteStream> openSim(const Simulator& sim) {
    return serial::openSerialPort(sim.devicePath(), serial::ptuSerialSettings());
}

TEST(PtuSimulator, EchoOnAndVerboseAfterPowerUp) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("PP ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "PP * Current Pan position is 0\r\n");
    port->write("PR ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "PR * 46.2857 seconds arc per position\r\n");
    port->write("ED ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "ED *\r\n");  // ED itself is still echoed
    port->write("FT ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "*\r\n");
    port->write("PP ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "* 0\r\n");
    port->write("E F L ");
    EXPECT_EQ(readUntil(*port, "enabled)\r\n"),
              "* Echoing OFF\r\n* ASCII terse mode\r\n* Limit bounds are ENABLED (soft limits "
              "enabled)\r\n");
    const auto s = sim.state();
    EXPECT_FALSE(s.echo);
    EXPECT_FALSE(s.verbose);
}

TEST(PtuSimulator, AnswersEachCommandOfOneWriteInOrder) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("ED FT ");
    readUntil(*port, "*\r\n*\r\n");
    port->write("PP TP PS\rPOS XYZ pr5 ");
    EXPECT_EQ(readUntil(*port, "Illegal argument\r\n! Illegal command\r\n! Illegal argument\r\n"),
              "* 0\r\n* 0\r\n* 1000\r\n! Illegal argument\r\n! Illegal command\r\n! Illegal "
              "argument\r\n");
}

TEST(PtuSimulator, RefusesOutOfLimitTargetsAndSpeedsAndNothingMoves) {
    ScaledClock clock(1.0);
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("ED FT ");
    readUntil(*port, "*\r\n*\r\n");
    const auto before = sim.state();
    port->write("PP99999 TP-99999 PS5000 PS5 ");
    const std::string got = readUntil(*port, "pos/sec\r\n");
    EXPECT_EQ(got, "! Maximum allowable Pan position is " + std::to_string(before.panMax) +
                       "\r\n! Minimum allowable Tilt position is " +
                       std::to_string(before.tiltMin) +
                       "\r\n! Pan speed cannot exceed 2902 positions/sec\r\n"
                       "! Motor speed cannot be less than 31 pos/sec\r\n");
    const auto after = sim.state();
    EXPECT_EQ(after.panTarget, 0);
    EXPECT_EQ(after.tiltTarget, 0);
    EXPECT_EQ(after.panSpeed, 1000);
    EXPECT_FALSE(after.moving);
}

TEST(PtuSimulator, ResolutionAndLimitsPerModel) {
    ScaledClock clock(1.0);
    SimulatorConfig config;
    config.model = Model::Ptu46_17_5;
    Simulator sim(config, clock);
    auto port = openSim(sim);
    port->write("ED FT PR TR PN PX TN TX ");
    const std::string got = readUntil(*port, "185.1428\r\n* 185.1428\r\n");
    EXPECT_THAT(got, HasSubstr("* 185.1428\r\n* 185.1428\r\n"));
    const auto s = sim.state();
    EXPECT_NEAR(s.panMax, 3095, 6);  // about +-159 degrees, measured at reset
    EXPECT_NEAR(s.tiltMin, -905, 6);
    EXPECT_THROW(parseModel("46-99"), std::invalid_argument);
}

// Motion in the model's time: on a ManualClock the `A` comes back when the trapezoid has
// run its course, and the clock shows how long that took.
TEST(PtuSimulator, AwaitAnswersWhenTheTrapezoidEnds) {
    ManualClock clock;
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("ED FT PB100 PS1000 PA2000 ");
    readUntil(*port, "*\r\n*\r\n*\r\n*\r\n*\r\n");
    const TimePoint start = clock.now();
    port->write("PP5000 ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "*\r\n");  // the position command answers at once
    EXPECT_TRUE(sim.state().moving);
    port->write("A ");
    EXPECT_EQ(readUntil(*port, "\r\n"), "*\r\n");
    const double took = toSeconds(clock.now() - start);
    // Base 100 pos/s, accelerate at 2000 to 1000, cruise, decelerate: 2*0.45 s + 4505/1000 s.
    EXPECT_NEAR(took, 5.405, 0.02);
    const auto s = sim.state();
    EXPECT_FALSE(s.moving);
    EXPECT_EQ(s.panPosition, 5000);
}

TEST(PtuSimulator, SlavedModeStoresMovesUntilAwait) {
    ManualClock clock;
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("ED FT S PP300 TP-200 ");
    readUntil(*port, "*\r\n*\r\n*\r\n*\r\n*\r\n");
    EXPECT_FALSE(sim.state().moving);
    EXPECT_EQ(sim.state().panPosition, 0);
    port->write("PO TO ");
    EXPECT_EQ(readUntil(*port, "* -200\r\n"), "* 300\r\n* -200\r\n");
    port->write("A PP TP ");
    EXPECT_EQ(readUntil(*port, "* -200\r\n"), "*\r\n* 300\r\n* -200\r\n");
}

TEST(PtuSimulator, ResetSendsItsTokensOneByOneAndMeasuresTheLimits) {
    ScaledClock clock(20.0);
    SimulatorConfig config;
    config.resetSeconds = 20.0;  // 1 s of real time, five legs of 0.2 s
    Simulator sim(config, clock);
    auto port = openSim(sim);
    port->write("ED FT PP1000 ");
    readUntil(*port, "*\r\n*\r\n*\r\n");
    const auto before = sim.state();
    const TimePoint start = clock.now();
    port->write("R ");
    const std::string first = readUntil(*port, "!T", 2000ms);
    EXPECT_THAT(first, ::testing::StartsWith("!T"));
    EXPECT_THAT(first, ::testing::Not(HasSubstr("*")));  // the stops are hit one by one
    EXPECT_TRUE(sim.state().resetting);
    const std::string rest = readUntil(*port, "*\r\n", 4000ms);
    EXPECT_EQ(first + rest, "!T!T!P!P*\r\n");
    EXPECT_GE(toSeconds(clock.now() - start), 20.0);  // the whole configured time, in model time
    const auto after = sim.state();
    EXPECT_EQ(after.resets, 1);
    EXPECT_EQ(after.panPosition, 0);
    EXPECT_EQ(after.tiltPosition, 0);
    EXPECT_FALSE(after.moving);
    EXPECT_NE(std::make_tuple(before.panMin, before.panMax, before.tiltMin, before.tiltMax),
              std::make_tuple(after.panMin, after.panMax, after.tiltMin, after.tiltMax));
}

TEST(PtuSimulator, HittingAStopWithLimitsOffSendsBangP) {
    ScaledClock clock(50.0);
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("ED FT LD PS2900 PP13000 ");
    readUntil(*port, "*\r\n*\r\n*\r\n*\r\n*\r\n");
    EXPECT_EQ(readUntil(*port, "!P", 3000ms), "!P");
    EXPECT_FALSE(sim.state().moving);
    EXPECT_EQ(sim.state().panPosition, geometryFor(Model::Ptu46_70).panStopMax);
}

TEST(PtuSimulator, FaultsAtTheWire) {
    ScaledClock clock(1.0);
    SimulatorConfig config;
    config.faults = serial::parseFaults("junk,split");
    Simulator sim(config, clock);
    auto port = openSim(sim);
    port->write("ED ");
    const std::string got = readUntil(*port, "ED *\r\n");
    EXPECT_THAT(got, HasSubstr("!T!T!P!P*"));  // junk first
    EXPECT_THAT(got, ::testing::EndsWith("ED *\r\n"));
}

// Issue 11: Player's (and ROS's) PTU-46 driver sends `ci` at start-up and `cv` with signed
// PS/TS for velocity control; the simulator answered "! Illegal command" to both.
TEST(PtuSimulator, SpeedControlModesAsOpenSourceDriversUseThem) {
    ScaledClock clock(20.0);
    Simulator sim({}, clock);
    auto port = openSim(sim);
    port->write("ED FT ");
    readUntil(*port, "*\r\n*\r\n");
    port->write("ci C ");
    EXPECT_EQ(readUntil(*port, "INDEPENDENT\r\n"), "*\r\n* Speed control mode is INDEPENDENT\r\n");
    port->write("cv C ");
    EXPECT_EQ(readUntil(*port, "VELOCITY\r\n"), "*\r\n* Speed control mode is PURE VELOCITY\r\n");
    EXPECT_TRUE(sim.state().velocityMode);

    // Signed speeds; the size still within PL..PU; positions are not commanded meanwhile.
    port->write("PS5000 PS-10 PP100 ");
    EXPECT_EQ(readUntil(*port, "(CI first)\r\n"),
              "! Pan speed cannot exceed 2902 positions/sec\r\n"
              "! Motor speed cannot be less than 31 pos/sec\r\n" +
                  std::string(kPositionInVelocityMode) + "\r\n");
    port->write("PS-500 TS300 PS ");
    EXPECT_EQ(readUntil(*port, "* -500\r\n"), "*\r\n*\r\n* -500\r\n");
    EXPECT_TRUE(testing::eventually(
        [&] { return sim.state().panPosition < -300 && sim.state().tiltPosition > 150; }));

    // A halt is speed 0: the axes come to rest.
    port->write("H ");
    readUntil(*port, "*\r\n");
    EXPECT_TRUE(testing::eventually([&] { return !sim.state().moving; }));
    const long restedAt = sim.state().panPosition;
    EXPECT_LT(restedAt, -300);

    // Running into the soft limit: the axis stops there and says !T.
    port->write("TS2000 ");
    EXPECT_THAT(readUntil(*port, "!T", 5000ms), HasSubstr("!T"));
    EXPECT_TRUE(testing::eventually([&] { return !sim.state().moving; }));
    EXPECT_EQ(sim.state().tiltPosition, sim.state().tiltMax);

    // Back to independent mode: positions again, speeds unsigned.
    port->write("CI PP100 ");
    readUntil(*port, "*\r\n*\r\n");
    EXPECT_FALSE(sim.state().velocityMode);
    EXPECT_TRUE(testing::eventually([&] { return sim.state().panPosition == 100; }));
    EXPECT_EQ(sim.state().panSpeed, 1000);  // the independent speed was kept
}

}  // namespace
}  // namespace rosa::ptu
