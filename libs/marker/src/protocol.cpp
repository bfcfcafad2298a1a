#include "rosa/marker/protocol.h"

#include <cctype>
#include <cstdio>

namespace rosa::marker {
namespace {

constexpr char kCommandOn = 'O';
constexpr char kCommandOff = 'X';
constexpr char kCommandBrightness = 'B';
constexpr char kCommandStatus = 'S';
constexpr char kCommandIdentity = 'V';
constexpr char kReplyOk = '*';
constexpr char kReplyError = '!';

template <class... Ts>
struct Overloaded : Ts... {
    using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

bool isDigit(char c) {
    return c >= '0' && c <= '9';
}

std::string threeDigits(int level) {
    char text[4];
    std::snprintf(text, sizeof text, "%03d", level);
    return text;
}

// "R1128": the LED's letter, 0/1, three digits.
std::string encodeLedState(Led led, const LedState& state) {
    return std::string(1, ledLetter(led)) + (state.on ? '1' : '0') + threeDigits(state.brightness);
}

constexpr std::size_t kLedStateLength = 5;

LedState decodeLedState(std::string_view text, Led expected, std::string_view line) {
    auto fail = [&](const std::string& why) {
        return MalformedReply("malformed reply \"" + quoteBytes(line) + "\": " + why);
    };
    if (text.size() != kLedStateLength) {
        throw fail("an LED state is 5 bytes");
    }
    if (text[0] != ledLetter(expected)) {
        throw fail(std::string("expected LED letter ") + ledLetter(expected));
    }
    if (text[1] != '0' && text[1] != '1') {
        throw fail("the on/off flag is not 0 or 1");
    }
    if (!isDigit(text[2]) || !isDigit(text[3]) || !isDigit(text[4])) {
        throw fail("the brightness is not three digits");
    }
    LedState state;
    state.on = text[1] == '1';
    state.brightness = (text[2] - '0') * 100 + (text[3] - '0') * 10 + (text[4] - '0');
    if (state.brightness > kMaxBrightness) {
        throw fail("brightness above 255");
    }
    return state;
}

}  // namespace

char ledLetter(Led led) {
    switch (led) {
        case Led::Rear:
            return 'R';
        case Led::Middle:
            return 'M';
        case Led::Front:
            return 'F';
    }
    return '?';
}

std::optional<Led> ledFromLetter(char letter) {
    for (Led led : kAllLeds) {
        if (ledLetter(led) == letter) {
            return led;
        }
    }
    return std::nullopt;
}

std::string encodeCommand(const Command& command) {
    return std::visit(Overloaded{
                          [](const TurnOn& c) {
                              return std::string{kCommandOn, ledLetter(c.led), '\r'};
                          },
                          [](const TurnOff& c) {
                              return std::string{kCommandOff, ledLetter(c.led), '\r'};
                          },
                          [](const SetBrightness& c) {
                              if (c.level < kMinBrightness || c.level > kMaxBrightness) {
                                  throw std::invalid_argument("brightness " +
                                                              std::to_string(c.level) +
                                                              " is out of range 0..255");
                              }
                              return std::string{kCommandBrightness, ledLetter(c.led)} +
                                     threeDigits(c.level) + '\r';
                          },
                          [](const QueryStatus&) {
                              return std::string{kCommandStatus, '\r'};
                          },
                          [](const QueryIdentity&) {
                              return std::string{kCommandIdentity, '\r'};
                          },
                      },
                      command);
}

std::string_view errorCodeText(ErrorCode code) {
    switch (code) {
        case ErrorCode::UnknownCommand:
            return "unknown command";
        case ErrorCode::UnknownLed:
            return "unknown LED letter";
        case ErrorCode::BadNumber:
            return "brightness missing or not 1 to 3 decimal digits";
        case ErrorCode::OutOfRange:
            return "brightness above 255";
        case ErrorCode::TooLong:
            return "command too long";
        case ErrorCode::Extra:
            return "unexpected bytes after the command";
    }
    return "unknown error";
}

std::optional<ErrorCode> errorCodeFromLetter(char letter) {
    for (ErrorCode code : {ErrorCode::UnknownCommand, ErrorCode::UnknownLed, ErrorCode::BadNumber,
                           ErrorCode::OutOfRange, ErrorCode::TooLong, ErrorCode::Extra}) {
        if (static_cast<char>(code) == letter) {
            return code;
        }
    }
    return std::nullopt;
}

DecodedCommand decodeCommand(std::string_view line) {
    if (line.empty()) {
        return ErrorCode::UnknownCommand;
    }
    if (line.size() > kMaxCommandLength) {
        return ErrorCode::TooLong;
    }
    const char letter = line[0];
    switch (letter) {
        case kCommandStatus:
        case kCommandIdentity:
            if (line.size() != 1) {
                return ErrorCode::Extra;
            }
            if (letter == kCommandStatus) {
                return DecodedCommand(std::in_place_index<0>, QueryStatus{});
            }
            return DecodedCommand(std::in_place_index<0>, QueryIdentity{});
        case kCommandOn:
        case kCommandOff:
        case kCommandBrightness:
            break;
        default:
            return ErrorCode::UnknownCommand;
    }
    if (line.size() < 2) {
        return ErrorCode::UnknownLed;
    }
    const std::optional<Led> led = ledFromLetter(line[1]);
    if (!led) {
        return ErrorCode::UnknownLed;
    }
    if (letter == kCommandOn || letter == kCommandOff) {
        if (line.size() != 2) {
            return ErrorCode::Extra;
        }
        if (letter == kCommandOn) {
            return DecodedCommand(std::in_place_index<0>, TurnOn{*led});
        }
        return DecodedCommand(std::in_place_index<0>, TurnOff{*led});
    }
    const std::string_view digits = line.substr(2);
    if (digits.empty() || digits.size() > 3) {
        return ErrorCode::BadNumber;
    }
    int level = 0;
    for (char c : digits) {
        if (!isDigit(c)) {
            return ErrorCode::BadNumber;
        }
        level = level * 10 + (c - '0');
    }
    if (level > kMaxBrightness) {
        return ErrorCode::OutOfRange;
    }
    return DecodedCommand(std::in_place_index<0>, SetBrightness{*led, level});
}

std::string encodeReply(const Reply& reply) {
    const std::string body =
        std::visit(Overloaded{
                       [](const LedReply& r) { return kReplyOk + encodeLedState(r.led, r.state); },
                       [](const StatusReply& r) {
                           std::string text{kReplyOk, kCommandStatus};
                           for (Led led : kAllLeds) {
                               text += encodeLedState(led, r.state[led]);
                           }
                           return text;
                       },
                       [](const IdentityReply& r) {
                           return std::string{kReplyOk, kCommandIdentity} + r.identity;
                       },
                       [](const ErrorReply& r) {
                           return std::string{kReplyError, static_cast<char>(r.code)};
                       },
                   },
                   reply);
    return body + "\r\n";
}

Reply decodeReply(std::string_view line) {
    auto fail = [&](const std::string& why) {
        return MalformedReply("malformed reply \"" + quoteBytes(line) + "\": " + why);
    };
    if (line.empty()) {
        throw fail("empty line");
    }
    if (line[0] == kReplyError) {
        if (line.size() != 2) {
            throw fail("an error reply is '!' and one letter");
        }
        const std::optional<ErrorCode> code = errorCodeFromLetter(line[1]);
        if (!code) {
            throw fail("unknown error letter");
        }
        return ErrorReply{*code};
    }
    if (line[0] != kReplyOk) {
        throw fail("a reply starts with '*' or '!'");
    }
    if (line.size() >= 2 && line[1] == kCommandStatus) {
        if (line.size() != 2 + kLedCount * kLedStateLength) {
            throw fail("a status reply is 17 bytes");
        }
        StatusReply reply;
        for (std::size_t i = 0; i < kLedCount; ++i) {
            reply.state[kAllLeds[i]] = decodeLedState(
                line.substr(2 + i * kLedStateLength, kLedStateLength), kAllLeds[i], line);
        }
        return reply;
    }
    if (line.size() >= 2 && line[1] == kCommandIdentity) {
        return IdentityReply{std::string(line.substr(2))};
    }
    if (line.size() != 1 + kLedStateLength) {
        throw fail("an LED reply is 6 bytes");
    }
    const std::optional<Led> led = ledFromLetter(line[1]);
    if (!led) {
        throw fail("unknown LED letter");
    }
    return LedReply{*led, decodeLedState(line.substr(1), *led, line)};
}

LineAssembler::LineAssembler(char terminator, char ignored, std::size_t maxLength)
    : terminator_(terminator), ignored_(ignored), maxLength_(maxLength) {}

std::vector<LineAssembler::Line> LineAssembler::feed(std::string_view bytes) {
    std::vector<Line> lines;
    for (char c : bytes) {
        if (c == terminator_) {
            lines.push_back(Line{partial_, overflowed_});
            partial_.clear();
            overflowed_ = false;
        } else if (c == ignored_) {
            continue;
        } else if (partial_.size() < maxLength_) {
            partial_ += c;
        } else {
            overflowed_ = true;
        }
    }
    return lines;
}

void LineAssembler::clear() {
    partial_.clear();
    overflowed_ = false;
}

std::string quoteBytes(std::string_view bytes) {
    std::string out;
    for (char c : bytes) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\r') {
            out += "\\r";
        } else if (c == '\n') {
            out += "\\n";
        } else if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (u >= 0x20 && u < 0x7f) {
            out += c;
        } else {
            char hex[5];
            std::snprintf(hex, sizeof hex, "\\x%02X", u);
            out += hex;
        }
    }
    return out;
}

}  // namespace rosa::marker
