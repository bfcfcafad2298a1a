#include "rosa/ptu/protocol.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace rosa::ptu {

std::string_view axisName(Axis axis) {
    return axis == Axis::Pan ? "Pan" : "Tilt";
}

const std::vector<CommandSpec>& commandTable() {
    using A = Argument;
    constexpr auto P = Axis::Pan;
    constexpr auto T = Axis::Tilt;
    static const std::vector<CommandSpec> table = {
        {"PP", CommandId::Position, P, A::Optional,
         "pan position: query, or set the absolute target"},
        {"TP", CommandId::Position, T, A::Optional,
         "tilt position: query, or set the absolute target"},
        {"PO", CommandId::Offset, P, A::Optional,
         "pan target as an offset from the current position; query the target"},
        {"TO", CommandId::Offset, T, A::Optional,
         "tilt target as an offset from the current position; query the target"},
        {"PR", CommandId::Resolution, P, A::QueryOnly, "pan resolution, arc-seconds per position"},
        {"TR", CommandId::Resolution, T, A::QueryOnly, "tilt resolution, arc-seconds per position"},
        {"PN", CommandId::MinPosition, P, A::QueryOnly, "minimum pan position (measured at reset)"},
        {"PX", CommandId::MaxPosition, P, A::QueryOnly, "maximum pan position (measured at reset)"},
        {"TN", CommandId::MinPosition, T, A::QueryOnly,
         "minimum tilt position (measured at reset)"},
        {"TX", CommandId::MaxPosition, T, A::QueryOnly,
         "maximum tilt position (measured at reset)"},
        {"L", CommandId::Limits, std::nullopt, A::None, "query soft limits"},
        {"LE", CommandId::LimitsEnable, std::nullopt, A::None, "enable soft limits"},
        {"LD", CommandId::LimitsDisable, std::nullopt, A::None, "disable soft limits"},
        {"I", CommandId::Immediate, std::nullopt, A::None,
         "immediate position execution (default)"},
        {"S", CommandId::Slaved, std::nullopt, A::None, "slaved position execution"},
        {"A", CommandId::Await, std::nullopt, A::None,
         "await the end of motion (slaved: start the stored moves)"},
        {"H", CommandId::Halt, std::nullopt, A::None, "halt both axes"},
        {"HP", CommandId::Halt, P, A::None, "halt pan"},
        {"HT", CommandId::Halt, T, A::None, "halt tilt"},
        {"PS", CommandId::Speed, P, A::Optional, "pan target speed, positions/s"},
        {"TS", CommandId::Speed, T, A::Optional, "tilt target speed, positions/s"},
        {"PA", CommandId::Acceleration, P, A::Optional, "pan acceleration, positions/s^2"},
        {"TA", CommandId::Acceleration, T, A::Optional, "tilt acceleration, positions/s^2"},
        {"PB", CommandId::BaseSpeed, P, A::Optional, "pan base (start-up) speed, positions/s"},
        {"TB", CommandId::BaseSpeed, T, A::Optional, "tilt base (start-up) speed, positions/s"},
        {"PU", CommandId::UpperSpeed, P, A::Optional, "pan upper speed bound, positions/s"},
        {"PL", CommandId::LowerSpeed, P, A::Optional, "pan lower speed bound, positions/s"},
        {"TU", CommandId::UpperSpeed, T, A::Optional, "tilt upper speed bound, positions/s"},
        {"TL", CommandId::LowerSpeed, T, A::Optional, "tilt lower speed bound, positions/s"},
        {"R", CommandId::Reset, std::nullopt, A::None,
         "reset: calibrate both axes at their stops, return home"},
        {"E", CommandId::Echo, std::nullopt, A::None, "query echo"},
        {"EE", CommandId::EchoEnable, std::nullopt, A::None, "echo on"},
        {"ED", CommandId::EchoDisable, std::nullopt, A::None, "echo off"},
        {"F", CommandId::Feedback, std::nullopt, A::None, "query feedback mode"},
        {"FV", CommandId::Verbose, std::nullopt, A::None, "verbose feedback"},
        {"FT", CommandId::Terse, std::nullopt, A::None, "terse feedback"},
        {"V", CommandId::Version, std::nullopt, A::None, "firmware version"},
        {"DS", CommandId::SaveSettings, std::nullopt, A::None, "save settings"},
        {"DR", CommandId::RestoreSaved, std::nullopt, A::None, "restore saved settings"},
        {"DF", CommandId::RestoreFactory, std::nullopt, A::None, "restore factory settings"},
        {"C", CommandId::SpeedMode, std::nullopt, A::None, "query the speed control mode"},
        {"CI", CommandId::SpeedIndependent, std::nullopt, A::None,
         "independent speed control (default): unsigned speeds, positions commanded"},
        {"CV", CommandId::SpeedVelocity, std::nullopt, A::None,
         "pure velocity control: PS/TS take a signed speed and the axis runs at it"},
    };
    return table;
}

const CommandSpec& commandFor(CommandId id, std::optional<Axis> axis) {
    for (const auto& spec : commandTable()) {
        if (spec.id == id && spec.axis == axis)
            return spec;
    }
    throw std::logic_error("no PTU command for this id and axis");
}

ParsedCommand parseCommand(std::string_view token) {
    std::string upper(token);
    std::transform(upper.begin(), upper.end(), upper.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    ParsedCommand parsed;
    for (const auto& spec : commandTable()) {
        if (upper.compare(0, spec.mnemonic.size(), spec.mnemonic) != 0)
            continue;
        if (parsed.spec == nullptr || spec.mnemonic.size() > parsed.spec->mnemonic.size())
            parsed.spec = &spec;
    }
    if (parsed.spec == nullptr)
        return parsed;
    const std::string_view rest = std::string_view(upper).substr(parsed.spec->mnemonic.size());
    if (rest.empty())
        return parsed;
    if (parsed.spec->argument != Argument::Optional) {
        parsed.illegalArgument = true;
        return parsed;
    }
    long value = 0;
    const char* begin = rest.data();
    const char* end = rest.data() + rest.size();
    if (*begin == '+')
        ++begin;
    const auto [ptr, err] = std::from_chars(begin, end, value);
    if (err != std::errc() || ptr != end || begin == end) {
        parsed.illegalArgument = true;
        return parsed;
    }
    parsed.value = value;
    return parsed;
}

std::string formatCommand(CommandId id, std::optional<Axis> axis, std::optional<long> value) {
    std::string text(commandFor(id, axis).mnemonic);
    if (value)
        text += std::to_string(*value);
    text += ' ';
    return text;
}

std::string numericReply(CommandId id, Axis axis, long value, bool verbose) {
    const std::string n = std::to_string(value);
    if (!verbose)
        return "* " + n;
    const std::string a(axisName(axis));
    switch (id) {
        case CommandId::Position:
            return "* Current " + a + " position is " + n;
        case CommandId::Offset:
            return "* Target " + a + " position is " + n;
        case CommandId::MinPosition:
            return "* Minimum " + a + " position is " + n;
        case CommandId::MaxPosition:
            return "* Maximum " + a + " position is " + n;
        case CommandId::Speed:
            return "* Target " + a + " speed is " + n + " positions/sec";
        case CommandId::Acceleration:
            return "* " + a + " acceleration is " + n + " positions/sec^2";
        case CommandId::BaseSpeed:
            return "* Current " + a + " base speed is " + n + " positions/sec";
        case CommandId::UpperSpeed:
            return "* Maximum " + a + " speed is " + n + " positions/sec";
        case CommandId::LowerSpeed:
            return "* Minimum " + a + " speed is " + n + " positions/sec";
        default:
            return "* " + n;
    }
}

std::string resolutionReply(double arcsecPerPosition, bool verbose) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", arcsecPerPosition);
    return verbose ? std::string("* ") + buf + " seconds arc per position"
                   : std::string("* ") + buf;
}

std::string limitsReply(bool enabled) {
    return enabled ? "* Limit bounds are ENABLED (soft limits enabled)"
                   : "* Limit bounds are DISABLED (hard limits only: use care)";
}

std::string echoReply(bool on) {
    return on ? "* Echoing ON" : "* Echoing OFF";
}

std::string feedbackReply(bool verbose) {
    return verbose ? "* ASCII verbose mode" : "* ASCII terse mode";
}

std::string speedModeReply(bool velocity) {
    return velocity ? "* Speed control mode is PURE VELOCITY"
                    : "* Speed control mode is INDEPENDENT";
}

std::string maxPositionError(Axis axis, long max) {
    return "! Maximum allowable " + std::string(axisName(axis)) + " position is " +
           std::to_string(max);
}

std::string minPositionError(Axis axis, long min) {
    return "! Minimum allowable " + std::string(axisName(axis)) + " position is " +
           std::to_string(min);
}

std::string maxSpeedError(Axis axis, long max) {
    return "! " + std::string(axisName(axis)) + " speed cannot exceed " + std::to_string(max) +
           " positions/sec";
}

std::string minSpeedError(long min) {
    return "! Motor speed cannot be less than " + std::to_string(min) + " pos/sec";
}

std::string stripAsyncTokens(std::string_view line, int* dropped) {
    std::string out;
    int count = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
        if (line[i] == '!' && i + 1 < line.size() && (line[i + 1] == 'P' || line[i + 1] == 'T')) {
            ++count;
            ++i;
            continue;
        }
        out.push_back(line[i]);
    }
    if (dropped != nullptr)
        *dropped = count;
    return out;
}

namespace {

bool startsWithNoCase(std::string_view text, std::string_view prefix) {
    if (text.size() < prefix.size())
        return false;
    for (std::size_t i = 0; i < prefix.size(); ++i) {
        if (std::toupper(static_cast<unsigned char>(text[i])) !=
            std::toupper(static_cast<unsigned char>(prefix[i]))) {
            return false;
        }
    }
    return true;
}

std::string_view trimLeft(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\r' || s.front() == '\n'))
        s.remove_prefix(1);
    return s;
}

}  // namespace

std::optional<Reply> parseReply(std::string_view line, std::string_view command) {
    const std::string clean = stripAsyncTokens(line);
    std::string_view rest = trimLeft(clean);
    // The echoed command (echo on): the letters and number as sent, then a delimiter.
    while (!command.empty() && command.back() == ' ')
        command.remove_suffix(1);
    if (!command.empty() && startsWithNoCase(rest, command))
        rest = trimLeft(rest.substr(command.size()));
    while (!rest.empty() && rest.back() == ' ')
        rest.remove_suffix(1);
    if (rest.empty() || (rest[0] != '*' && rest[0] != '!'))
        return std::nullopt;
    if (rest.size() > 1 && rest[1] != ' ')
        return std::nullopt;
    for (const char c : rest) {
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
            return std::nullopt;
    }
    Reply reply;
    reply.ok = rest[0] == '*';
    reply.text = std::string(trimLeft(rest.substr(1)));
    reply.line = std::string(line);
    return reply;
}

std::optional<double> replyNumber(std::string_view text) {
    for (std::size_t i = 0; i < text.size(); ++i) {
        const bool digit = std::isdigit(static_cast<unsigned char>(text[i])) != 0;
        const bool sign = (text[i] == '-' || text[i] == '+') && i + 1 < text.size() &&
                          std::isdigit(static_cast<unsigned char>(text[i + 1])) != 0;
        if (!digit && !sign)
            continue;
        const std::string number(text.substr(i));
        char* end = nullptr;
        const double value = std::strtod(number.c_str(), &end);
        if (end != number.c_str())
            return value;
    }
    return std::nullopt;
}

}  // namespace rosa::ptu
