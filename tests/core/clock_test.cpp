#include <gtest/gtest.h>

#include <thread>

#include "rosa/core/clock.h"

using namespace std::chrono_literals;

TEST(ManualClock, MovesOnlyWhenTold) {
    rosa::ManualClock clock;
    const auto start = clock.now();
    EXPECT_EQ(clock.now(), start);
    clock.sleepFor(250ms);
    EXPECT_EQ(clock.now() - start, 250ms);
    clock.advance(1s);
    EXPECT_EQ(clock.now() - start, 1250ms);
}

TEST(ManualClock, WaitUntilWakesOnAdvance) {
    rosa::ManualClock clock;
    const auto target = clock.now() + 5s;
    bool woke = false;
    std::thread waiter([&] {
        clock.waitUntil(target);
        woke = true;
    });
    clock.advance(2s);
    clock.advance(3s);
    waiter.join();
    EXPECT_TRUE(woke);
    EXPECT_GE(clock.now(), target);
}

TEST(ScaledClock, RunsFasterThanRealTime) {
    rosa::ScaledClock clock(1000.0);
    const auto a = clock.now();
    clock.sleepFor(2s);  // 2 ms of real time
    EXPECT_GE(clock.now() - a, 2s);
}
