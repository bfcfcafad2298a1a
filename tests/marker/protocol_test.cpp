// The marker protocol's codec, table by table: the bytes docs/marker-protocol.md promises.
#include <gtest/gtest.h>

#include "rosa/marker/board.h"
#include "rosa/marker/protocol.h"

namespace rosa::marker {
namespace {

TEST(MarkerProtocol, EncodesEveryCommandAsDocumented) {
    const std::vector<std::pair<Command, std::string>> table = {
        {TurnOn{Led::Rear}, "OR\r"},
        {TurnOn{Led::Middle}, "OM\r"},
        {TurnOff{Led::Front}, "XF\r"},
        {SetBrightness{Led::Rear, 0}, "BR000\r"},
        {SetBrightness{Led::Middle, 7}, "BM007\r"},
        {SetBrightness{Led::Front, 255}, "BF255\r"},
        {QueryStatus{}, "S\r"},
        {QueryIdentity{}, "V\r"},
    };
    for (const auto& [command, bytes] : table) {
        EXPECT_EQ(encodeCommand(command), bytes);
        // And back: every encoded command decodes to itself.
        const DecodedCommand decoded = decodeCommand(bytes.substr(0, bytes.size() - 1));
        ASSERT_TRUE(std::holds_alternative<Command>(decoded)) << quoteBytes(bytes);
        EXPECT_EQ(encodeCommand(std::get<Command>(decoded)), bytes);
    }
}

TEST(MarkerProtocol, RefusesToEncodeALevelOutOfRange) {
    EXPECT_THROW(encodeCommand(SetBrightness{Led::Rear, 256}), std::invalid_argument);
    EXPECT_THROW(encodeCommand(SetBrightness{Led::Rear, -1}), std::invalid_argument);
}

TEST(MarkerProtocol, DecodesShortBrightnessNumbers) {
    const DecodedCommand decoded = decodeCommand("BM5");
    ASSERT_TRUE(std::holds_alternative<Command>(decoded));
    const auto& set = std::get<SetBrightness>(std::get<Command>(decoded));
    EXPECT_EQ(set.led, Led::Middle);
    EXPECT_EQ(set.level, 5);
}

TEST(MarkerProtocol, AnswersEveryBadCommandWithItsError) {
    const std::vector<std::pair<std::string, ErrorCode>> table = {
        {"Q", ErrorCode::UnknownCommand},
        {"o", ErrorCode::UnknownCommand},
        {"O", ErrorCode::UnknownLed},
        {"OZ", ErrorCode::UnknownLed},
        {"BQ100", ErrorCode::UnknownLed},
        {"ORX", ErrorCode::Extra},
        {"S1", ErrorCode::Extra},
        {"VV", ErrorCode::Extra},
        {"BR", ErrorCode::BadNumber},
        {"BR1000", ErrorCode::BadNumber},
        {"BR1a", ErrorCode::BadNumber},
        {"BR-1", ErrorCode::BadNumber},
        {"BR256", ErrorCode::OutOfRange},
        {"BR999", ErrorCode::OutOfRange},
        {"BR123456789", ErrorCode::TooLong},
    };
    for (const auto& [line, code] : table) {
        const DecodedCommand decoded = decodeCommand(line);
        ASSERT_TRUE(std::holds_alternative<ErrorCode>(decoded)) << line;
        EXPECT_EQ(std::get<ErrorCode>(decoded), code) << line;
    }
}

TEST(MarkerProtocol, EncodesAndDecodesReplies) {
    BoardState state;
    state[Led::Rear] = {true, 128};
    state[Led::Middle] = {false, 64};
    state[Led::Front] = {true, 255};
    const std::vector<std::pair<Reply, std::string>> table = {
        {LedReply{Led::Rear, {true, 128}}, "*R1128\r\n"},
        {LedReply{Led::Front, {false, 0}}, "*F0000\r\n"},
        {StatusReply{state}, "*SR1128M0064F1255\r\n"},
        {IdentityReply{"ROSA-MARKER 1"}, "*VROSA-MARKER 1\r\n"},
        {ErrorReply{ErrorCode::UnknownLed}, "!L\r\n"},
        {ErrorReply{ErrorCode::TooLong}, "!F\r\n"},
    };
    for (const auto& [reply, bytes] : table) {
        EXPECT_EQ(encodeReply(reply), bytes);
        const Reply back = decodeReply(bytes.substr(0, bytes.size() - 2));
        EXPECT_EQ(encodeReply(back), bytes);
    }
}

TEST(MarkerProtocol, RefusesMalformedReplies) {
    for (const std::string line :
         {"", "R1128", "*R112", "*R11280", "*Z1128", "*R2128", "*R1x28", "*R1256", "!", "!LL", "!Q",
          "*SR1128M0064", "*SR1128F0064M1255", "*", "* 1"}) {
        EXPECT_THROW(decodeReply(line), MalformedReply) << line;
    }
}

TEST(MarkerProtocol, MalformedReplyMessageQuotesTheLine) {
    try {
        decodeReply("*R1\x85");
        FAIL();
    } catch (const MalformedReply& error) {
        EXPECT_NE(std::string(error.what()).find("*R1\\x85"), std::string::npos) << error.what();
    }
}

TEST(MarkerProtocol, LedNames) {
    EXPECT_EQ(parseLedName("rear"), Led::Rear);
    EXPECT_EQ(parseLedName("Middle"), Led::Middle);
    EXPECT_EQ(parseLedName("FRONT"), Led::Front);
    EXPECT_THROW(parseLedName("left"), std::invalid_argument);
    EXPECT_STREQ(ledName(Led::Front), "front");
}

TEST(MarkerProtocol, ByteTimeIsTenBitsAt2400Baud) {
    using Milliseconds = std::chrono::duration<double, std::milli>;
    EXPECT_NEAR(Milliseconds(kByteTime).count(), 4.1667, 0.001);
}

TEST(LineAssembler, SplitsLinesAcrossFeedsAndDropsIgnoredBytes) {
    LineAssembler lines('\r', '\n', 8);
    EXPECT_TRUE(lines.feed("O").empty());
    const auto done = lines.feed("R\r\nS\rB");
    ASSERT_EQ(done.size(), 2u);
    EXPECT_EQ(done[0].text, "OR");
    EXPECT_EQ(done[1].text, "S");
    EXPECT_FALSE(done[0].overflowed);
    const auto rest = lines.feed("F1\r");
    ASSERT_EQ(rest.size(), 1u);
    EXPECT_EQ(rest[0].text, "BF1");
}

TEST(LineAssembler, ReportsOverflowAndResynchronises) {
    LineAssembler lines('\r', '\n', 4);
    const auto done = lines.feed("ABCDEFGH\rOR\r");
    ASSERT_EQ(done.size(), 2u);
    EXPECT_TRUE(done[0].overflowed);
    EXPECT_EQ(done[1].text, "OR");
    EXPECT_FALSE(done[1].overflowed);
}

TEST(BoardModel, BrightnessSetWhileOffIsRememberedAndAppliedWhenTurnedOn) {
    BoardModel board;
    EXPECT_EQ(board.state()[Led::Rear], (LedState{false, 0}));  // power-up
    const Reply set = board.applyLine("BR200");
    EXPECT_EQ(std::get<LedReply>(set).state, (LedState{false, 200}));
    EXPECT_EQ(board.state()[Led::Rear].lightLevel(), 0);  // still dark
    const Reply on = board.applyLine("OR");
    EXPECT_EQ(std::get<LedReply>(on).state, (LedState{true, 200}));
    EXPECT_EQ(board.state()[Led::Rear].lightLevel(), 200);
    board.applyLine("XR");
    EXPECT_EQ(board.state()[Led::Rear], (LedState{false, 200}));
    board.applyLine("OR");
    EXPECT_EQ(board.state()[Led::Rear].lightLevel(), 200);
    // The other LEDs never moved.
    EXPECT_EQ(board.state()[Led::Middle], (LedState{false, 0}));
    EXPECT_EQ(board.state()[Led::Front], (LedState{false, 0}));
}

TEST(BoardModel, RefusedCommandsChangeNothing) {
    BoardModel board;
    board.applyLine("BF100");
    const BoardState before = board.state();
    for (const char* bad : {"BF256", "OZ", "Q", "BF1x", "OFF"}) {
        EXPECT_TRUE(std::holds_alternative<ErrorReply>(board.applyLine(bad))) << bad;
    }
    EXPECT_EQ(board.state(), before);
}

}  // namespace
}  // namespace rosa::marker
