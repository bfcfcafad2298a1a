// libFuzzer target: arbitrary bytes on the two serial lines, as the PTU and marker-board
// drivers read them from the device and as the simulators read them from the host. A
// malformed line must end in a typed refusal (MalformedReply, an error code, an illegal
// command, nullopt), never a crash; whatever decodes must encode to bytes that decode to
// the same encoding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "rosa/marker/protocol.h"
#include "rosa/ptu/protocol.h"

namespace {

std::string_view withoutLineEnd(std::string_view bytes) {
    while (!bytes.empty() && (bytes.back() == '\n' || bytes.back() == '\r')) {
        bytes.remove_suffix(1);
    }
    return bytes;
}

void markerLine(std::string_view line) {
    using namespace rosa::marker;
    try {
        const std::string encoded = encodeReply(decodeReply(line));
        if (encodeReply(decodeReply(withoutLineEnd(encoded))) != encoded) {
            __builtin_trap();
        }
    } catch (const MalformedReply&) {
    }
    const DecodedCommand decoded = decodeCommand(line);
    if (const auto* command = std::get_if<Command>(&decoded)) {
        const std::string encoded = encodeCommand(*command);
        const DecodedCommand again = decodeCommand(withoutLineEnd(encoded));
        const auto* back = std::get_if<Command>(&again);
        if (!back || encodeCommand(*back) != encoded) {
            __builtin_trap();
        }
    }
}

void ptuLine(std::string_view line, std::string_view command) {
    using namespace rosa::ptu;
    int dropped = 0;
    (void)stripAsyncTokens(line, &dropped);
    if (auto reply = parseReply(line, command)) {
        (void)replyNumber(reply->text);
    }
    const ParsedCommand parsed = parseCommand(line);
    if (parsed.spec && !parsed.illegalArgument) {
        // A command the controller accepts formats back to a token it parses alike.
        const std::string text = formatCommand(parsed.spec->id, parsed.spec->axis, parsed.value);
        const ParsedCommand again = parseCommand(withoutLineEnd(std::string_view(text).substr(
            0, text.find(' ') == std::string::npos ? text.size() : text.find(' '))));
        if (again.spec != parsed.spec || again.value != parsed.value) {
            __builtin_trap();
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    // The first byte cuts the stream into reads, to exercise partial lines.
    const std::size_t chunk = 1 + data[0] % 16;
    const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
    rosa::marker::LineAssembler fromBoard('\n', '\r', 64);
    rosa::marker::LineAssembler fromHost('\r', '\n', rosa::marker::kMaxCommandLength);
    for (std::size_t at = 0; at < bytes.size(); at += chunk) {
        const std::string_view piece = bytes.substr(at, chunk);
        for (const auto& line : fromBoard.feed(piece)) {
            markerLine(line.text);
        }
        for (const auto& line : fromHost.feed(piece)) {
            if (!line.overflowed) {
                markerLine(line.text);
            }
        }
    }
    // The PTU: the input is a reply line; its first word is the command it answered.
    const std::string_view line = withoutLineEnd(bytes);
    const std::size_t space = line.find(' ');
    ptuLine(line, line.substr(0, space == std::string_view::npos ? line.size() : space));
    return 0;
}
