// Which localization fixes the engine takes (issue 22): one that jumps from the odometry's
// estimate by more than its own uncertainty and the odometry's drift allow is refused,
// unless the operator armed relocalize(); the geofence keeps the same uncertainty as its
// margin, grown by the distance driven since the last accepted fix.
#include <gtest/gtest.h>

#include <cmath>

#include "rig.h"

using namespace rosa;
using namespace rosa::mobility;
using rosa::mobility::testing::Rig;
using rosa::mobility::testing::straight;
using rosa::mobility::testing::straightDistance;

namespace {

EngineConfig fence(double reach) {
    EngineConfig c;
    c.geofence.reach_mm = reach;
    return c;
}

TEST(FixGate, AFixWithinItsUncertaintyIsTakenAndOneBeyondIsRefusedWithTheNumbers) {
    Rig rig;  // at the origin, nothing driven: 3 x (20 mm + 0.5 % of the range) allowed
    EXPECT_TRUE(rig.engine.positionFix(50.0, 0.0, std::nullopt, rig.clock.now()).ok);
    EXPECT_EQ(rig.engine.status().position_source, "localization");
    // Now the last fix's own sigma (20.25 mm) counts too: 3 x (20 + 20.25) = 120.75 mm.
    EXPECT_TRUE(rig.engine.positionFix(50.0, 118.0, std::nullopt, rig.clock.now()).ok);
    const auto r = rig.engine.positionFix(50.0, 400.0, std::nullopt, rig.clock.now());
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("jumps 282 mm"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("relocalize"), std::string::npos) << r.reason;
    EXPECT_NEAR(rig.engine.status().pose.y_mm, 118.0, 1e-9);  // never applied
}

TEST(FixGate, TheAllowanceGrowsWithTheDistanceDrivenSinceTheLastFix) {
    Rig rig;
    // Refused at rest: 300 mm off.
    EXPECT_FALSE(rig.engine.positionFix(300.0, 0.0, std::nullopt, rig.clock.now()).ok);
    ASSERT_TRUE(rig.engine.drive(straightDistance(200, 3000), 1).ok);
    ASSERT_TRUE(rig.runToEnd(1));
    EXPECT_NEAR(rig.engine.status().driven_since_fix_mm, 3000, 30);
    // After 3 m of odometry (10 % drift bound: 300 mm more), the same offset is taken.
    const Pose at = rig.engine.status().pose;
    EXPECT_TRUE(rig.engine.positionFix(at.x_mm + 300.0, at.y_mm, std::nullopt, rig.clock.now()).ok);
    EXPECT_NEAR(rig.engine.status().driven_since_fix_mm, 0, 1e-9);
}

TEST(FixGate, AHeadingThatTurnsTooFarIsRefused) {
    Rig rig;
    const auto r = rig.engine.positionFix(0.0, 0.0, -kPi / 2, rig.clock.now());  // reversed
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("turns the heading by 180 deg"), std::string::npos) << r.reason;
    EXPECT_TRUE(rig.engine.positionFix(0.0, 0.0, kPi / 2 + degToRad(10), rig.clock.now()).ok);
}

TEST(FixGate, RelocalizeTakesTheNextFixOnlyAndThenTheGateHoldsAgain) {
    Rig rig;
    rig.engine.relocalize();
    EXPECT_TRUE(rig.engine.status().relocalize_armed);
    // An out-of-range fix does not use it up.
    EXPECT_FALSE(rig.engine.positionFix(1e9, 0.0, std::nullopt, rig.clock.now()).ok);
    EXPECT_TRUE(rig.engine.positionFix(5000.0, 0.0, std::nullopt, rig.clock.now()).ok);
    EXPECT_FALSE(rig.engine.status().relocalize_armed);
    EXPECT_FALSE(rig.engine.positionFix(0.0, 0.0, std::nullopt, rig.clock.now()).ok);
    EXPECT_NEAR(rig.engine.status().pose.x_mm, 5000.0, 1e-9);
}

// The issue's attack, on the engine: a 2 m tether, three times "drive to the fence, then a
// fix at (0, 0)". Before, the rover ended 5.9 m out; now every such fix is refused and the
// rover never passes the fence.
TEST(FixGate, FixesAtTheLanderDoNotWalkTheRoverThroughTheFence) {
    Rig rig(Rig::quietSimulation(), fence(2000));
    double farthest = 0.0;
    for (std::uint64_t leg = 1; leg <= 3; ++leg) {
        if (rig.engine.drive(straight(200), leg).ok)
            rig.run(20, true, [&] {
                farthest = std::max(
                    farthest, std::hypot(rig.drive.truePose().x_mm, rig.drive.truePose().y_mm));
            });
        rig.run(1.5);
        EXPECT_FALSE(rig.engine.positionFix(0.0, 0.0, std::nullopt, rig.clock.now()).ok);
    }
    EXPECT_LT(farthest, 2000.0);
    EXPECT_GT(farthest, 1500.0);
}

// The fence's margin is the estimate's uncertainty: the longer the rover drives on odometry
// alone, the farther from the fence it stops; a fresh fix gives the room back.
TEST(FixGate, TheGeofenceMarginGrowsWithTheDistanceDrivenSinceTheLastFix) {
    EngineConfig c = fence(3000);
    Rig rig(Rig::quietSimulation(), c);
    // 1.5 m out and back: at the origin again, with 3 m driven since the start pose.
    ASSERT_TRUE(rig.engine.drive(straightDistance(300, 1500), 1).ok);
    ASSERT_TRUE(rig.runToEnd(1));
    ASSERT_TRUE(rig.engine.drive(straightDistance(-300, 1500), 2).ok);
    ASSERT_TRUE(rig.runToEnd(2));
    EXPECT_NEAR(rig.engine.status().position_uncertainty_mm, 300, 5);
    // 2.6 m out would now pass the fence by its 300 + 260 mm margin ...
    const auto refused = rig.engine.drive(straightDistance(300, 2600), 3);
    EXPECT_FALSE(refused.ok);
    EXPECT_NE(refused.reason.find("driven since the last accepted fix"), std::string::npos)
        << refused.reason;
    // ... and with a fix here (uncertainty 3 x 20 mm) it is taken.
    ASSERT_TRUE(rig.engine.positionFix(rig.engine.status().pose, rig.clock.now()).ok);
    EXPECT_NEAR(rig.engine.status().position_uncertainty_mm, 60, 1);
    EXPECT_TRUE(rig.engine.drive(straightDistance(300, 2600), 4).ok);
}

TEST(FixGate, SetPoseIsTheNewReference) {
    Rig rig;
    ASSERT_TRUE(rig.engine.drive(straightDistance(300, 1000), 1).ok);
    ASSERT_TRUE(rig.runToEnd(1));
    EXPECT_GT(rig.engine.status().position_uncertainty_mm, 90);
    ASSERT_TRUE(rig.engine.setPose({100, 200, 0}).ok);
    EXPECT_EQ(rig.engine.status().position_uncertainty_mm, 0.0);
    EXPECT_FALSE(rig.engine.positionFix(400.0, 200.0, std::nullopt, rig.clock.now()).ok);
}

TEST(FixGate, TheSettingsAreRangeChecked) {
    EngineConfig c;
    c.fix_gate.sigmas = 0.0;
    EXPECT_THROW(validate(c), InvalidParameter);
    c = {};
    c.fix_gate.drift_fraction = std::nan("");
    EXPECT_THROW(validate(c), InvalidParameter);
    c = {};
    c.watchdog_timeout = Duration::zero();  // off is nullopt, never 0
    EXPECT_THROW(validate(c), InvalidParameter);
    c.watchdog_timeout.reset();
    EXPECT_NO_THROW(validate(c));
}

}  // namespace
