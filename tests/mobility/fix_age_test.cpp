// A stereo fix describes where the rover was when the lander's frames were exposed, up to a
// second before the message arrives; while the rover drives, the engine carries it forward
// by the odometry's motion since then instead of putting the rover back.
#include <gtest/gtest.h>

#include "rig.h"
#include "rosa/mobility/protocol.h"

using namespace rosa;
using namespace rosa::mobility;
using rosa::mobility::testing::Rig;

TEST(FixAge, AnOldFixIsCarriedForwardByTheMotionSince) {
    Rig rig;
    DriveCommand c;
    c.mode = DriveMode::Straight;
    c.speed_mm_s = 100;
    ASSERT_TRUE(rig.engine.drive(c, 1).ok);
    rig.run(3.0);  // up to speed, heading +Y (the default start)
    const TimePoint exposed = rig.clock.now();
    const double yThen = rig.engine.status().pose.y_mm;
    rig.run(0.8);  // the tracker detects, triangulates, sends
    const double moved = rig.engine.status().pose.y_mm - yThen;
    ASSERT_GT(moved, 70);
    // The fix says: 50 mm to the right of where odometry had it, at the time of exposure.
    ASSERT_TRUE(rig.engine.positionFix(50.0, yThen, std::nullopt, exposed).ok);
    const Pose now = rig.engine.status().pose;
    EXPECT_NEAR(now.x_mm, 50.0, 1.0);
    EXPECT_NEAR(now.y_mm, yThen + moved, 1.0);  // not put back by `moved`
    // The same fix taken as "now" (no age) would have put the rover back.
    Rig other;
    ASSERT_TRUE(other.engine.drive(c, 1).ok);
    other.run(3.8);
    ASSERT_TRUE(other.engine.positionFix(50.0, yThen, std::nullopt, other.clock.now()).ok);
    EXPECT_NEAR(other.engine.status().pose.y_mm, yThen, 1.0);
}

TEST(FixAge, TheAgeTravelsInTheMessageAndIsRangeChecked) {
    const auto f = protocol::localizationFromJson(
        {{"frame", "site"}, {"x_mm", 1.0}, {"y_mm", 2.0}, {"age_ms", 640.0}});
    ASSERT_TRUE(f.age_ms);
    EXPECT_EQ(*f.age_ms, 640.0);
    for (double bad : {-1.0, 10001.0, 1e308})
        EXPECT_THROW(protocol::localizationFromJson(
                         {{"frame", "site"}, {"x_mm", 1.0}, {"y_mm", 2.0}, {"age_ms", bad}}),
                     std::invalid_argument)
            << bad;
}
