// The PTU-46 protocol table: parsing, reply and error texts, reading replies.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include "rosa/ptu/protocol.h"

namespace rosa::ptu {
namespace {

TEST(PtuProtocol, EveryMnemonicIsUniqueAndParsesToItself) {
    std::set<std::string_view> seen;
    for (const auto& spec : commandTable()) {
        EXPECT_TRUE(seen.insert(spec.mnemonic).second) << spec.mnemonic;
        const ParsedCommand parsed = parseCommand(spec.mnemonic);
        ASSERT_NE(parsed.spec, nullptr) << spec.mnemonic;
        EXPECT_EQ(parsed.spec, &spec);
        EXPECT_FALSE(parsed.value);
        EXPECT_FALSE(parsed.illegalArgument);
    }
    EXPECT_EQ(seen.size(), 43u);  // 40, and C CI CV (speed control modes)
}

struct ParseCase {
    const char* token;
    const char* mnemonic;  // nullptr: illegal command
    std::optional<long> value;
    bool illegalArgument;
};

class PtuParse : public ::testing::TestWithParam<ParseCase> {};

TEST_P(PtuParse, ByLongestPrefix) {
    const ParseCase& c = GetParam();
    const ParsedCommand parsed = parseCommand(c.token);
    if (c.mnemonic == nullptr) {
        EXPECT_EQ(parsed.spec, nullptr) << c.token;
        return;
    }
    ASSERT_NE(parsed.spec, nullptr) << c.token;
    EXPECT_EQ(parsed.spec->mnemonic, c.mnemonic);
    EXPECT_EQ(parsed.value, c.value);
    EXPECT_EQ(parsed.illegalArgument, c.illegalArgument);
}

INSTANTIATE_TEST_SUITE_P(
    Table, PtuParse,
    ::testing::Values(
        ParseCase{"PP", "PP", std::nullopt, false}, ParseCase{"PP-500", "PP", -500, false},
        ParseCase{"tp297", "TP", 297, false}, ParseCase{"PP+12", "PP", 12, false},
        ParseCase{"POS", "PO", std::nullopt, true}, ParseCase{"PO-30", "PO", -30, false},
        ParseCase{"PR5", "PR", std::nullopt, true}, ParseCase{"PP1.5", "PP", std::nullopt, true},
        ParseCase{"PP-", "PP", std::nullopt, true}, ParseCase{"LD", "LD", std::nullopt, false},
        ParseCase{"LX", "L", std::nullopt, true}, ParseCase{"HP", "HP", std::nullopt, false},
        ParseCase{"ed", "ED", std::nullopt, false}, ParseCase{"FT", "FT", std::nullopt, false},
        ParseCase{"XYZ", nullptr, std::nullopt, false},
        ParseCase{"P", nullptr, std::nullopt, false}, ParseCase{"Q", nullptr, std::nullopt, false},
        ParseCase{"ci", "CI", std::nullopt, false}, ParseCase{"CV", "CV", std::nullopt, false},
        ParseCase{"C", "C", std::nullopt, false}, ParseCase{"CX", "C", std::nullopt, true}));

TEST(PtuProtocol, FormatsCommandsWithTheSpaceDelimiter) {
    EXPECT_EQ(formatCommand(CommandId::Position, Axis::Pan, -500), "PP-500 ");
    EXPECT_EQ(formatCommand(CommandId::Position, Axis::Tilt), "TP ");
    EXPECT_EQ(formatCommand(CommandId::EchoDisable, std::nullopt), "ED ");
    EXPECT_EQ(formatCommand(CommandId::Halt, Axis::Tilt), "HT ");
    EXPECT_THROW(formatCommand(CommandId::Reset, Axis::Pan), std::logic_error);
}

TEST(PtuProtocol, VerboseAndTerseReplyTexts) {
    EXPECT_EQ(numericReply(CommandId::Position, Axis::Pan, 0, true), "* Current Pan position is 0");
    EXPECT_EQ(numericReply(CommandId::Position, Axis::Tilt, -12, true),
              "* Current Tilt position is -12");
    EXPECT_EQ(numericReply(CommandId::Offset, Axis::Pan, 0, true), "* Target Pan position is 0");
    EXPECT_EQ(numericReply(CommandId::MinPosition, Axis::Pan, -3100, true),
              "* Minimum Pan position is -3100");
    EXPECT_EQ(numericReply(CommandId::MaxPosition, Axis::Pan, 3101, true),
              "* Maximum Pan position is 3101");
    EXPECT_EQ(numericReply(CommandId::Speed, Axis::Pan, 1000, true),
              "* Target Pan speed is 1000 positions/sec");
    EXPECT_EQ(numericReply(CommandId::Acceleration, Axis::Pan, 2000, true),
              "* Pan acceleration is 2000 positions/sec^2");
    EXPECT_EQ(numericReply(CommandId::BaseSpeed, Axis::Pan, 1000, true),
              "* Current Pan base speed is 1000 positions/sec");
    EXPECT_EQ(numericReply(CommandId::UpperSpeed, Axis::Pan, 2902, true),
              "* Maximum Pan speed is 2902 positions/sec");
    EXPECT_EQ(numericReply(CommandId::LowerSpeed, Axis::Pan, 31, true),
              "* Minimum Pan speed is 31 positions/sec");
    EXPECT_EQ(numericReply(CommandId::Position, Axis::Pan, 1000, false), "* 1000");
    EXPECT_EQ(resolutionReply(185.1428, true), "* 185.1428 seconds arc per position");
    EXPECT_EQ(resolutionReply(46.2857, false), "* 46.2857");
    EXPECT_EQ(limitsReply(true), "* Limit bounds are ENABLED (soft limits enabled)");
    EXPECT_EQ(limitsReply(false), "* Limit bounds are DISABLED (hard limits only: use care)");
    EXPECT_EQ(echoReply(true), "* Echoing ON");
    EXPECT_EQ(echoReply(false), "* Echoing OFF");
    EXPECT_EQ(feedbackReply(true), "* ASCII verbose mode");
    EXPECT_EQ(feedbackReply(false), "* ASCII terse mode");
}

TEST(PtuProtocol, ErrorTextsAsSeenOnHardware) {
    EXPECT_EQ(maxPositionError(Axis::Pan, 3090), "! Maximum allowable Pan position is 3090");
    EXPECT_EQ(minPositionError(Axis::Tilt, -903), "! Minimum allowable Tilt position is -903");
    EXPECT_EQ(maxSpeedError(Axis::Pan, 1985), "! Pan speed cannot exceed 1985 positions/sec");
    EXPECT_EQ(minSpeedError(31), "! Motor speed cannot be less than 31 pos/sec");
    EXPECT_EQ(kIllegalArgument, "! Illegal argument");
}

TEST(PtuProtocol, DropsAsyncTokensButNotErrorTexts) {
    int dropped = 0;
    EXPECT_EQ(stripAsyncTokens("!T!T!P!P*", &dropped), "*");
    EXPECT_EQ(dropped, 4);
    EXPECT_EQ(stripAsyncTokens("!P* 22"), "* 22");
    EXPECT_EQ(stripAsyncTokens("! Pan speed cannot exceed 1985 positions/sec"),
              "! Pan speed cannot exceed 1985 positions/sec");
}

TEST(PtuProtocol, ReadsRepliesWithAndWithoutEcho) {
    auto r = parseReply("PP * 22", "PP");
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->ok);
    EXPECT_EQ(r->text, "22");
    r = parseReply("* 22", "PP");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->text, "22");
    r = parseReply("!PPP-99999 ! Maximum allowable Pan position is 3090", "PP-99999");
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->ok);
    EXPECT_EQ(r->text, "Maximum allowable Pan position is 3090");
    r = parseReply("*", "FT");
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->ok);
    EXPECT_EQ(r->text, "");
    r = parseReply("!T!T!P!P*", "R");
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->ok);
    EXPECT_FALSE(parseReply("\x85\xff* 1", "PP"));
    EXPECT_FALSE(parseReply("*22", "PP"));
    EXPECT_FALSE(parseReply("hello", "PP"));
    EXPECT_FALSE(parseReply("", "PP"));
}

TEST(PtuProtocol, ReadsNumbersNotTruncated) {
    EXPECT_DOUBLE_EQ(*replyNumber("185.1428 seconds arc per position"), 185.1428);
    EXPECT_DOUBLE_EQ(*replyNumber("Current Pan position is -12"), -12.0);
    EXPECT_DOUBLE_EQ(*replyNumber("1000"), 1000.0);
    EXPECT_FALSE(replyNumber("Echoing ON"));
}

}  // namespace
}  // namespace rosa::ptu
