#pragma once
// Text that came from the wire (a command's fields, a sender's name, a parser's message
// quoting them) goes back out in replies, statuses and the log. It may be any byte
// string; nlohmann::json::dump throws type_error 316 on invalid UTF-8, which would lose the
// reply or the status. These replace each invalid byte with U+FFFD instead
// (docs/safety.md, "rosad").

#include <string>

#include <nlohmann/json.hpp>

namespace rosa::rosad {

// j.dump(), with invalid UTF-8 in its strings replaced by U+FFFD: never throws for text.
inline std::string dumpSafe(const nlohmann::json& j, int indent = -1) {
    return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

// `text` as valid UTF-8 (invalid bytes replaced by U+FFFD), for a field that a library
// encoder will dump with the throwing default.
inline std::string validUtf8(const std::string& text) {
    return nlohmann::json::parse(dumpSafe(nlohmann::json(text))).get<std::string>();
}

}  // namespace rosa::rosad
