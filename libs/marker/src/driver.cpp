#include "rosa/marker/driver.h"

#include <spdlog/spdlog.h>

namespace rosa::marker {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

// The longest reply: "*S" + three LED states + CR LF.
constexpr std::size_t kLongestReply = 2 + 3 * 5 + 2;

bool replyAnswers(const Command& command, const Reply& reply) {
    if (std::holds_alternative<ErrorReply>(reply)) {
        return true;
    }
    if (std::holds_alternative<QueryStatus>(command)) {
        return std::holds_alternative<StatusReply>(reply);
    }
    if (std::holds_alternative<QueryIdentity>(command)) {
        return std::holds_alternative<IdentityReply>(reply);
    }
    const auto* led = std::get_if<LedReply>(&reply);
    if (!led) {
        return false;
    }
    return std::visit(
        [&](const auto& c) -> bool {
            using C = std::decay_t<decltype(c)>;
            if constexpr (std::is_same_v<C, TurnOn> || std::is_same_v<C, TurnOff> ||
                          std::is_same_v<C, SetBrightness>) {
                return c.led == led->led;
            } else {
                return false;
            }
        },
        command);
}

// A line may carry noise before the reply (junk at power-up): the reply is the longest
// tail that starts with '*' or '!' and decodes.
std::optional<Reply> findReply(const std::string& line) {
    for (std::size_t start = 0; start < line.size(); ++start) {
        if (line[start] != '*' && line[start] != '!') {
            continue;
        }
        try {
            return decodeReply(std::string_view(line).substr(start));
        } catch (const MalformedReply&) {
        }
    }
    return std::nullopt;
}

}  // namespace

BoardRefused::BoardRefused(ErrorCode code, const std::string& command)
    : std::runtime_error("the marker board refused \"" + quoteBytes(command) +
                         "\": " + std::string(errorCodeText(code))),
      code_(code) {}

MarkerBoard::MarkerBoard(std::unique_ptr<serial::ByteStream> stream, DriverOptions options)
    : owned_(std::move(stream)), stream_(*owned_), options_(options) {}

MarkerBoard::MarkerBoard(serial::ByteStream& stream, DriverOptions options)
    : stream_(stream), options_(options) {}

std::unique_ptr<MarkerBoard> MarkerBoard::open(const std::string& path, int baud,
                                               DriverOptions options) {
    serial::SerialSettings settings = serial::markerSerialSettings();
    settings.baud = baud;
    return std::make_unique<MarkerBoard>(serial::openSerialPort(path, settings), options);
}

Reply MarkerBoard::transact(const Command& command) {
    const std::string bytes = encodeCommand(command);
    // The command's and the longest reply's own time on the line, then the time-out.
    const auto wireTime = std::chrono::duration_cast<milliseconds>(
        kByteTime * static_cast<long>(bytes.size() + kLongestReply));
    std::string lastNoise;
    for (int attempt = 1; attempt <= options_.attempts; ++attempt) {
        stream_.discardInput();
        // The leading CR ends whatever half command the board may hold (a previous
        // attempt cut short); the board ignores an empty line.
        stream_.write(attempt == 1 ? bytes : "\r" + bytes);
        LineAssembler lines('\n', '\r', 256);
        const auto deadline = steady_clock::now() + wireTime + options_.replyTimeout;
        while (true) {
            const auto left =
                std::chrono::duration_cast<milliseconds>(deadline - steady_clock::now());
            if (left.count() <= 0) {
                break;
            }
            const std::string received = stream_.read(64, left);
            for (const LineAssembler::Line& line : lines.feed(received)) {
                const std::optional<Reply> reply = findReply(line.text);
                if (!reply) {
                    lastNoise = line.text;
                    spdlog::debug("marker: ignoring \"{}\"", quoteBytes(line.text));
                    continue;
                }
                if (!replyAnswers(command, *reply)) {
                    spdlog::debug("marker: ignoring stale reply \"{}\"", quoteBytes(line.text));
                    continue;
                }
                if (const auto* error = std::get_if<ErrorReply>(&*reply)) {
                    throw BoardRefused(error->code, bytes);
                }
                return *reply;
            }
        }
        spdlog::debug("marker: no reply to \"{}\" (attempt {} of {})", quoteBytes(bytes), attempt,
                      options_.attempts);
    }
    std::string message = "no reply from the marker board on " + stream_.description() + " to \"" +
                          quoteBytes(bytes) + "\" after " + std::to_string(options_.attempts) +
                          " attempts";
    if (!lastNoise.empty()) {
        message += " (last line received: \"" + quoteBytes(lastNoise) + "\")";
    }
    throw NoReply(message);
}

std::string MarkerBoard::identify() {
    return std::get<IdentityReply>(transact(QueryIdentity{})).identity;
}

BoardState MarkerBoard::status() {
    return std::get<StatusReply>(transact(QueryStatus{})).state;
}

LedState MarkerBoard::ledCommand(const Command& command) {
    return std::get<LedReply>(transact(command)).state;
}

LedState MarkerBoard::turnOn(Led led) {
    return ledCommand(TurnOn{led});
}
LedState MarkerBoard::turnOff(Led led) {
    return ledCommand(TurnOff{led});
}
LedState MarkerBoard::setBrightness(Led led, int level) {
    if (level < kMinBrightness || level > kMaxBrightness) {
        throw std::invalid_argument("brightness " + std::to_string(level) + " for the " +
                                    std::string(ledName(led)) + " LED is out of range 0..255");
    }
    return ledCommand(SetBrightness{led, level});
}

}  // namespace rosa::marker
