#pragma once
// The marker board's serial protocol (docs/marker-protocol.md), the single source for the
// driver and the simulator: what a command and a reply look like on the wire, how to
// encode them and how to decode them. No I/O here.
//
// Host -> board: one ASCII command ending in CR ("OR\r", "BF128\r", "S\r").
// Board -> host: one reply line ending in CR LF ("*R1128\r\n", "!L\r\n").

#include "rosa/core/led.h"

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace rosa::marker {

inline constexpr int kMinBrightness = 0;    // completely dark
inline constexpr int kMaxBrightness = 255;  // fully on (8-bit PWM)
inline constexpr int kBaud = 2400;          // 8N1: 10 bits on the line per byte
// 1 start + 8 data + 1 stop bits at 2400 baud: 4.1667 ms per byte.
inline constexpr std::chrono::nanoseconds kByteTime{10'000'000'000LL / kBaud};
// The longest command ("BR255") before its CR; longer input is refused with !F.
inline constexpr std::size_t kMaxCommandLength = 8;
inline constexpr std::string_view kIdentity = "ROSA-MARKER 1";

// The wire letter: 'R', 'M', 'F'.
char ledLetter(Led led);
std::optional<Led> ledFromLetter(char letter);

struct LedState {
    bool on = false;
    int brightness = 0;  // remembered while off; applied when turned on
    // What the LED emits: its brightness when on, 0 when off.
    int lightLevel() const { return on ? brightness : 0; }
    bool operator==(const LedState& other) const {
        return on == other.on && brightness == other.brightness;
    }
    bool operator!=(const LedState& other) const { return !(*this == other); }
};

struct BoardState {
    std::array<LedState, kLedCount> leds{};
    LedState& operator[](Led led) { return leds[static_cast<std::size_t>(led)]; }
    const LedState& operator[](Led led) const { return leds[static_cast<std::size_t>(led)]; }
    bool operator==(const BoardState& other) const { return leds == other.leds; }
    bool operator!=(const BoardState& other) const { return !(*this == other); }
};

// ---- Commands (host -> board) ----
struct TurnOn {
    Led led;
};
struct TurnOff {
    Led led;
};
struct SetBrightness {
    Led led;
    int level;  // kMinBrightness..kMaxBrightness
};
struct QueryStatus {};
struct QueryIdentity {};
using Command = std::variant<TurnOn, TurnOff, SetBrightness, QueryStatus, QueryIdentity>;

// The bytes of a command, its CR included. std::invalid_argument for a level out of range.
std::string encodeCommand(const Command& command);

// Why the board refused a command: the letter after '!' in its reply.
enum class ErrorCode : char {
    UnknownCommand = 'C',  // the first byte is no command letter
    UnknownLed = 'L',      // the LED letter is not R, M or F
    BadNumber = 'N',       // brightness missing, not decimal, or more than 3 digits
    OutOfRange = 'R',      // brightness above kMaxBrightness
    TooLong = 'F',         // more than kMaxCommandLength bytes before the CR
    Extra = 'X',           // bytes after a complete command (e.g. "ORX", "S1")
};
std::string_view errorCodeText(ErrorCode code);  // "unknown LED letter"
std::optional<ErrorCode> errorCodeFromLetter(char letter);

// Decodes one command line, its CR already removed: the command, or the error the board
// answers with.
using DecodedCommand = std::variant<Command, ErrorCode>;
DecodedCommand decodeCommand(std::string_view line);

// ---- Replies (board -> host) ----
struct LedReply {  // to TurnOn, TurnOff, SetBrightness: the LED's state afterwards
    Led led;
    LedState state;
};
struct StatusReply {
    BoardState state;
};
struct IdentityReply {
    std::string identity;
};
struct ErrorReply {
    ErrorCode code;
};
using Reply = std::variant<LedReply, StatusReply, IdentityReply, ErrorReply>;

// The bytes of a reply, its CR LF included.
std::string encodeReply(const Reply& reply);

// A reply line that does not follow the protocol (line noise, a dropped byte).
class MalformedReply : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};
// Decodes one reply line, CR LF already removed. Throws MalformedReply quoting the line.
Reply decodeReply(std::string_view line);

// Splits a byte stream into lines: bytes go in as they arrive, whole lines come out.
// `terminator` ends a line and is removed; `ignored` bytes are dropped (LF on the board's
// input, CR on the host's). A line longer than `maxLength` is cut off and reported as
// overflowed so the caller can answer !F and resynchronise at the next terminator.
class LineAssembler {
  public:
    struct Line {
        std::string text;
        bool overflowed = false;
    };
    LineAssembler(char terminator, char ignored, std::size_t maxLength);
    // Feeds bytes; returns the lines they complete (often none).
    std::vector<Line> feed(std::string_view bytes);
    void clear();

  private:
    char terminator_;
    char ignored_;
    std::size_t maxLength_;
    std::string partial_;
    bool overflowed_ = false;
};

// Quotes bytes for messages: printable ASCII as is, the rest as \r, \n, \xNN.
std::string quoteBytes(std::string_view bytes);

}  // namespace rosa::marker
