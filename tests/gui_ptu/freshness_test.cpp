// rosa::Freshness (libs/core/include/rosa/core/freshness.h), the staleness all three
// windows' controllers share, on a ManualClock.
#include <gtest/gtest.h>

#include "rosa/core/freshness.h"

namespace rosa {
namespace {

using std::chrono::milliseconds;

TEST(Freshness, UnknownThenFreshThenStaleAtPeriodPlusGrace) {
    ManualClock clock;
    Freshness f(clock, milliseconds(100));
    EXPECT_FALSE(f.known());
    EXPECT_FALSE(f.stale());  // nothing arrived: unknown, not stale
    EXPECT_FALSE(f.age());
    f.touch();
    EXPECT_TRUE(f.fresh());
    EXPECT_EQ(f.limit(), milliseconds(400));  // 100 ms + the 300 ms minimum grace
    clock.advance(milliseconds(400));
    EXPECT_TRUE(f.fresh());
    clock.advance(milliseconds(1));
    EXPECT_TRUE(f.stale());
    EXPECT_EQ(*f.age(), milliseconds(401));
    f.touch();
    EXPECT_TRUE(f.fresh());
    f.reset();
    EXPECT_FALSE(f.known());
}

TEST(Freshness, GraceIsHalfALongPeriod) {
    ManualClock clock;
    EXPECT_EQ(Freshness(clock, std::chrono::seconds(1)).limit(), milliseconds(1500));
    EXPECT_EQ(Freshness(clock, std::chrono::seconds(4)).limit(), milliseconds(6000));
}

TEST(Freshness, AgesReadAsAnOperatorReadsThem) {
    EXPECT_EQ(formatAge(milliseconds(640)), "0.6 s");
    EXPECT_EQ(formatAge(milliseconds(12400)), "12 s");
    EXPECT_EQ(formatAge(std::chrono::minutes(3)), "3 min");
}

}  // namespace
}  // namespace rosa
