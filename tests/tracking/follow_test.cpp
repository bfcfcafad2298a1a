// The follow step against hand-worked cases (thesis eqs. 5.1-5.2, seed-notes item 9's sign).
#include "rosa/tracking/follow.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace rosa::tracking;

TEST(FollowStep, InsideTheSafeZoneNoMove) {
    for (const cv::Point2d p : {cv::Point2d{320, 240}, cv::Point2d{270, 200}, cv::Point2d{370, 280},
                                cv::Point2d{300, 260}}) {
        const FollowStep s = followStep(p);
        EXPECT_TRUE(s.inside()) << p;
        EXPECT_EQ(s.panMoveDeg, 0);
        EXPECT_EQ(s.tiltMoveDeg, 0);
    }
}

TEST(FollowStep, EachEdgeMovesOnlyItsAxis) {
    // Just right of the zone: pan -(371-320)/640*45 = -3.5859375, tilt untouched.
    FollowStep s = followStep({371, 240});
    EXPECT_FALSE(s.insideX);
    EXPECT_TRUE(s.insideY);
    EXPECT_DOUBLE_EQ(s.panMoveDeg, -51.0 / 640 * 45);
    EXPECT_EQ(s.tiltMoveDeg, 0);
    s = followStep({269, 240});  // left: pan positive
    EXPECT_DOUBLE_EQ(s.panMoveDeg, 51.0 / 640 * 45);
    s = followStep({320, 281});  // below: tilt down (negative)
    EXPECT_EQ(s.panMoveDeg, 0);
    EXPECT_DOUBLE_EQ(s.tiltMoveDeg, -41.0 / 480 * 35);
    s = followStep({320, 199});  // above: tilt up
    EXPECT_DOUBLE_EQ(s.tiltMoveDeg, 41.0 / 480 * 35);
}

TEST(FollowStep, BothAxesAndTheCorners) {
    const FollowStep s = followStep({0, 480});
    EXPECT_DOUBLE_EQ(s.panMoveDeg, 22.5);
    EXPECT_DOUBLE_EQ(s.tiltMoveDeg, -17.5);
    const FollowStep t = followStep({640, 0});
    EXPECT_DOUBLE_EQ(t.panMoveDeg, -22.5);
    EXPECT_DOUBLE_EQ(t.tiltMoveDeg, 17.5);
}

TEST(FollowStep, FieldOfViewAndImageAreSettings) {
    FollowSettings s;
    s.hfovDeg = 44.8;
    s.vfovDeg = 34.4;
    const FollowStep step = followStep({480, 400}, s);
    EXPECT_DOUBLE_EQ(step.panMoveDeg, -160.0 / 640 * 44.8);
    EXPECT_DOUBLE_EQ(step.tiltMoveDeg, -160.0 / 480 * 34.4);
}

TEST(FollowStep, RefusesNonsense) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(followStep({nan, 240}), std::invalid_argument);
    EXPECT_THROW(followStep({320, 1e308 * 10}), std::invalid_argument);
    FollowSettings s;
    s.hfovDeg = 0;
    EXPECT_THROW(followStep({320, 240}, s), std::invalid_argument);
    s.hfovDeg = 45;
    s.safeZone = {1000, 80};
    EXPECT_THROW(followStep({320, 240}, s), std::invalid_argument);
}
