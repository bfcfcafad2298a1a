// The camera's hub payloads: a frame survives the wire byte for byte, and anything else is
// refused with a reason.
#include <gtest/gtest.h>

#include "rosa/camera_protocol/protocol.h"

namespace rosa::camera_protocol {
namespace {

std::vector<std::uint8_t> someJpeg() {
    return {0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3, 0xFF, 0xD9};
}

TEST(CameraProtocol, AFrameRoundTrips) {
    FrameHeader h;
    h.sequence = 0x0102030405060708ULL;
    h.captureTimeUs = 1765000000123456;
    h.width = 640;
    h.height = 480;
    h.quality = 80;
    h.pose = {true, -2000.5, 12.25, 179.5};
    const auto payload = encodeFrame(h, someJpeg());
    ASSERT_EQ(payload.size(), kFrameHeaderBytes + someJpeg().size());
    // Little-endian on the wire, as docs/camera-protocol.md says.
    EXPECT_EQ(payload[0], 'R');
    EXPECT_EQ(payload[3], '1');
    EXPECT_EQ(payload[4], 64);
    EXPECT_EQ(payload[6], 1);  // pose valid
    EXPECT_EQ(payload[8], 0x08);
    EXPECT_EQ(payload[15], 0x01);
    EXPECT_EQ(payload[24], 640 & 0xff);
    EXPECT_EQ(payload[25], 640 >> 8);
    EXPECT_EQ(payload[56], someJpeg().size());
    const CameraFrame f = decodeFrame(payload);
    EXPECT_EQ(f.header.sequence, h.sequence);
    EXPECT_EQ(f.header.captureTimeUs, h.captureTimeUs);
    EXPECT_EQ(f.header.width, 640);
    EXPECT_EQ(f.header.height, 480);
    EXPECT_EQ(f.header.quality, 80);
    EXPECT_TRUE(f.header.pose.valid);
    EXPECT_DOUBLE_EQ(f.header.pose.xMm, -2000.5);
    EXPECT_DOUBLE_EQ(f.header.pose.yMm, 12.25);
    EXPECT_DOUBLE_EQ(f.header.pose.headingDeg, 179.5);
    EXPECT_EQ(f.jpeg, someJpeg());
}

TEST(CameraProtocol, MalformedFramesAreRefusedWithTheReason) {
    FrameHeader h;
    h.width = 4;
    h.height = 4;
    const auto good = encodeFrame(h, someJpeg());
    auto expectRefused = [](std::vector<std::uint8_t> bytes, const std::string& why) {
        try {
            decodeFrame(bytes);
            ADD_FAILURE() << "accepted; expected: " << why;
        } catch (const FrameError& e) {
            EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
        }
    };
    expectRefused({good.begin(), good.begin() + 10}, "shorter than its 64-byte header");
    auto bad = good;
    bad[0] = 'X';
    expectRefused(bad, "RCF1");
    bad = good;
    bad.pop_back();
    expectRefused(bad, "JPEG bytes but carries");
    bad = good;
    bad[64] = 0;
    expectRefused(bad, "not a JPEG");
    bad = good;
    bad[24] = bad[25] = 0;
    expectRefused(bad, "image size 0");
    bad = good;
    bad[4] = 200;
    expectRefused(bad, "header length");
}

TEST(CameraProtocol, StreamSettingsTakeDefaultsAndRefuseWhatIsOutOfRange) {
    const StreamSettings defaults{5, 640, 480, 80};
    EXPECT_EQ(settingsFromJson(nlohmann::json::object(), defaults), defaults);
    const StreamSettings s = settingsFromJson({{"rate_hz", 15}, {"quality", 60}}, defaults);
    EXPECT_EQ(s.rateHz, 15);
    EXPECT_EQ(s.quality, 60);
    EXPECT_EQ(s.width, 640);
    EXPECT_THROW(settingsFromJson({{"rate_hz", 0}}, defaults), std::invalid_argument);
    EXPECT_THROW(settingsFromJson({{"rate_hz", 31}}, defaults), std::invalid_argument);
    EXPECT_THROW(settingsFromJson({{"width", 640.5}}, defaults), std::invalid_argument);
    EXPECT_THROW(settingsFromJson({{"quality", 0}}, defaults), std::invalid_argument);
    EXPECT_THROW(settingsFromJson({{"fps", 5}}, defaults), std::invalid_argument);
    EXPECT_THROW(settingsFromJson({{"rate_hz", "fast"}}, defaults), std::invalid_argument);
}

TEST(CameraProtocol, StatusRoundTrips) {
    CameraStatus s;
    s.state = "failed";
    s.reason = "no frame from V4L2 device 0: unplugged or stalled";
    s.source = "V4L2 device 0 (/dev/video0)";
    s.settings = {15, 320, 240, 70};
    s.sequence = 41;
    s.framesSent = 40;
    s.failures = 2;
    const CameraStatus back = statusFromJson(statusToJson(s));
    EXPECT_EQ(back.state, s.state);
    EXPECT_EQ(back.reason, s.reason);
    EXPECT_EQ(back.settings, s.settings);
    EXPECT_EQ(back.sequence, 41u);
    EXPECT_EQ(back.failures, 2u);
    EXPECT_THROW(statusFromJson({{"state", "off"}}), std::invalid_argument);
}

}  // namespace
}  // namespace rosa::camera_protocol
