#include "rosa/core/log.h"

#include <spdlog/sinks/stdout_sinks.h>

#include <memory>
#include <stdexcept>

namespace rosa {

void initLogging(const std::string& program, const std::string& level) {
    const auto parsed = spdlog::level::from_str(level);
    if (parsed == spdlog::level::off && level != "off") {
        throw std::invalid_argument("unknown log level '" + level +
                                    "' (trace, debug, info, warn, error, off)");
    }
    // Not registered by name, so a second call (tests) simply replaces the default.
    auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    auto logger = std::make_shared<spdlog::logger>(program, sink);
    logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [" + program + "] [%l] %v");
    logger->set_level(parsed);
    spdlog::set_default_logger(logger);
}

}  // namespace rosa
