#include <gtest/gtest.h>

#include "rosa/mobility/can_frames.h"

using namespace rosa::mobility::can;

namespace {

TEST(CanFrames, SpeedCommandBytes) {
    const Frame f = encode(SpeedCommand{Node::Right, -123.4, 0x2A, true});
    EXPECT_EQ(f.id, 0x102u);
    EXPECT_EQ(f.dlc, 4);
    // -1234 = 0xFB2E
    EXPECT_EQ(toString(f), "102#FB2E2A01");
    const auto d = std::get<SpeedCommand>(decode(f));
    EXPECT_EQ(d.node, Node::Right);
    EXPECT_DOUBLE_EQ(d.speed_mm_s, -123.4);
    EXPECT_EQ(d.sequence, 0x2A);
    EXPECT_TRUE(d.enable);
}

TEST(CanFrames, StatusBytesAndWrap) {
    const Frame f = encode(MotorStatus{Node::Left, -2, 250.0, kStatusEnabled, 7});
    EXPECT_EQ(toString(f), "181#FFFFFFFE09C40107");
    const auto s = std::get<MotorStatus>(decode(f));
    EXPECT_EQ(s.encoder_counts, -2);
    EXPECT_DOUBLE_EQ(s.speed_mm_s, 250.0);
    EXPECT_EQ(s.flags, kStatusEnabled);
    EXPECT_EQ(s.sequence, 7);
}

TEST(CanFrames, EmergencyStop) {
    const Frame f = encode(EmergencyStop{StopReason::Watchdog});
    EXPECT_EQ(toString(f), "010#02");
    EXPECT_EQ(std::get<EmergencyStop>(decode(f)).reason, StopReason::Watchdog);
}

TEST(CanFrames, MalformedFramesAreRefusedWithAReason) {
    auto expectError = [](Frame f, const std::string& words) {
        try {
            decode(f);
            FAIL() << toString(f);
        } catch (const FrameError& e) {
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
    };
    Frame f = encode(SpeedCommand{Node::Left, 10, 1, true});
    f.dlc = 3;
    expectError(f, "has DLC 3, expected 4");
    f = encode(SpeedCommand{Node::Left, 10, 1, true});
    f.id = 0x105;
    expectError(f, "unknown motor node 5");
    f.id = 0x300;
    expectError(f, "not a motor-controller frame");
    f.id = 0x12345;
    expectError(f, "11-bit");
    f = encode(SpeedCommand{Node::Left, 10, 1, true});
    f.data[3] = 0x80;
    expectError(f, "reserved flag bits");
    f = encode(EmergencyStop{});
    f.data[0] = 9;
    expectError(f, "unknown reason code 9");
    EXPECT_THROW(encode(SpeedCommand{Node::Left, 5000, 0, true}), FrameError);
}

TEST(CanFrames, EveryByteOfRandomFramesDecodesOrFailsCleanly) {
    // No crash and no other exception type on arbitrary identifiers, lengths and bytes.
    std::uint32_t state = 12345;
    auto next = [&] { return state = state * 1103515245u + 12345u; };
    for (int i = 0; i < 20000; ++i) {
        Frame f;
        f.id = next() % 0x800;
        if (i % 3 == 0)
            f.id = 0x100 + next() % 0x100;
        f.dlc = static_cast<std::uint8_t>(next() % 10);
        for (auto& b : f.data)
            b = static_cast<std::uint8_t>(next() >> 16);
        try {
            decode(f);
        } catch (const FrameError&) {
        }
    }
}

}  // namespace
