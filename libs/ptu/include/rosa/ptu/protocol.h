#pragma once
// The PTU-46 controller's ASCII protocol (docs/ptu-protocol.md): the command table, the
// parsing rule (longest command prefix), and the reply and error texts. The simulator
// speaks it and the driver reads it; both use this one table.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rosa::ptu {

enum class Axis { Pan, Tilt };
std::string_view axisName(Axis axis);  // "Pan", "Tilt"

enum class CommandId {
    Position,          // PP TP: query / set absolute target
    Offset,            // PO TO: set target as offset / query target
    Resolution,        // PR TR
    MinPosition,       // PN TN
    MaxPosition,       // PX TX
    Speed,             // PS TS
    Acceleration,      // PA TA
    BaseSpeed,         // PB TB
    UpperSpeed,        // PU TU
    LowerSpeed,        // PL TL
    Halt,              // H (both), HP HT
    Limits,            // L
    LimitsEnable,      // LE
    LimitsDisable,     // LD
    Immediate,         // I
    Slaved,            // S
    Await,             // A
    Reset,             // R
    Echo,              // E
    EchoEnable,        // EE
    EchoDisable,       // ED
    Feedback,          // F
    Verbose,           // FV
    Terse,             // FT
    Version,           // V
    SaveSettings,      // DS
    RestoreSaved,      // DR
    RestoreFactory,    // DF
    SpeedMode,         // C: query the speed control mode
    SpeedIndependent,  // CI: independent (default): unsigned speeds, positions commanded
    SpeedVelocity      // CV: pure velocity: PS/TS take a signed speed, the axis runs at it
};

enum class Argument {
    None,      // the command takes no number
    Optional,  // without a number it is a query, with one it sets
    QueryOnly  // a query; a number is an illegal argument
};

struct CommandSpec {
    std::string_view mnemonic;  // upper case, e.g. "PP"
    CommandId id;
    std::optional<Axis> axis;  // the axis it concerns, if one
    Argument argument;
    std::string_view meaning;  // for help texts and docs
};

// Every command the controller knows, in the order of the manual's table.
const std::vector<CommandSpec>& commandTable();
// The entry for (id, axis); throws std::logic_error if there is none.
const CommandSpec& commandFor(CommandId id, std::optional<Axis> axis = std::nullopt);

// One command token as the controller parses it.
struct ParsedCommand {
    const CommandSpec* spec = nullptr;  // null: illegal command
    std::optional<long> value;          // the number, if one was given
    bool illegalArgument = false;       // letters or a number where none fit
};

// Parses one token (no delimiter), case-insensitive, by longest command prefix:
// "pp-500" -> PP with -500; "POS" -> PO with an illegal argument; "XYZ" -> illegal command.
ParsedCommand parseCommand(std::string_view token);

// Wire text of a command: "PP-500 " (the space is the delimiter).
std::string formatCommand(CommandId id, std::optional<Axis> axis, std::optional<long> value = {});

// --- replies ------------------------------------------------------------------------------
inline constexpr std::string_view kLineEnd = "\r\n";
inline constexpr std::string_view kIllegalCommand = "! Illegal command";
inline constexpr std::string_view kIllegalArgument = "! Illegal argument";
inline constexpr std::string_view kVersionText =
    "* Pan-Tilt Controller v1.09.0b, (C)1996 Directed Perception, Inc., All Rights Reserved";

// "* Current Pan position is 0" (verbose) or "* 0" (terse), for the numeric queries.
std::string numericReply(CommandId id, Axis axis, long value, bool verbose);
// "* 46.2857 seconds arc per position" or "* 46.2857".
std::string resolutionReply(double arcsecPerPosition, bool verbose);
std::string limitsReply(bool enabled);    // "* Limit bounds are ENABLED (soft limits enabled)"
std::string echoReply(bool on);           // "* Echoing ON"
std::string feedbackReply(bool verbose);  // "* ASCII verbose mode"
// "* Speed control mode is INDEPENDENT" / "* Speed control mode is PURE VELOCITY".
std::string speedModeReply(bool velocity);
// A position command in pure velocity mode (without line end).
inline constexpr std::string_view kPositionInVelocityMode =
    "! Position commands are not executed in pure velocity mode (CI first)";

// Refusals (without line end).
std::string maxPositionError(Axis axis, long max);  // "! Maximum allowable Pan position is 3090"
std::string minPositionError(Axis axis, long min);  // "! Minimum allowable Tilt position is -903"
std::string maxSpeedError(Axis axis, long max);  // "! Pan speed cannot exceed 1985 positions/sec"
std::string minSpeedError(long min);             // "! Motor speed cannot be less than 31 pos/sec"

// --- reading replies (the driver's side) --------------------------------------------------
// Drops asynchronous "!P"/"!T" tokens (not "! P...", which is an error text) anywhere in
// `line`; returns how many were dropped through `dropped`.
std::string stripAsyncTokens(std::string_view line, int* dropped = nullptr);

// A reply line, with echo and asynchronous tokens removed.
struct Reply {
    bool ok = false;   // '*' (true) or '!' (false)
    std::string text;  // after "* " or "! ", e.g. "22" or "Illegal argument"
    std::string line;  // the reply as received, for messages
};
// Parses a line (without CR LF) that answered `command` (e.g. "PP" or "PP-500"); with echo
// on the line starts with the echoed command. nullopt if it is not a reply (garbage).
std::optional<Reply> parseReply(std::string_view line, std::string_view command);

// The first number in a reply text ("22", "46.2857 seconds arc per position",
// "Current Pan position is -12"); nullopt if there is none.
std::optional<double> replyNumber(std::string_view text);

}  // namespace rosa::ptu
