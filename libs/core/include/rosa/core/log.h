#pragma once
// One logging set-up for every program: spdlog to stderr, "[time] [program] [level] text".
// Libraries log through spdlog's default logger; programs call initLogging() once.

#include <spdlog/spdlog.h>

#include <string>

namespace rosa {

// level: trace, debug, info, warn, error, off. Throws std::invalid_argument on another word.
void initLogging(const std::string& program, const std::string& level = "info");

}  // namespace rosa
