#pragma once
// rosad's configuration (docs/rosad.md): a JSON file, normally /etc/rosa/rosad.json,
// overridden by command-line flags. Each module reads its own section under "modules".

#include <cstddef>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"

namespace rosa::rosad {

struct DaemonConfig {
    Endpoint hub{"127.0.0.1", 5600};
    std::string secretFile = "/etc/rosa/hub.secret";
    std::string name = "rosad";  // the daemon's hub module name
    std::string logLevel = "info";
    bool simulate = false;  // run the modules against their simulated hardware
    Duration tickPeriod = std::chrono::milliseconds(20);
    // {"marker": {"enabled": true, "port": "/dev/rosa-marker", ...}, "mobility": {...}}
    nlohmann::json modules = nlohmann::json::object();

    // A module is enabled unless its section says "enabled": false.
    bool moduleEnabled(const std::string& module) const;
    // The module's section ({} when absent).
    const nlohmann::json& moduleSection(const std::string& module) const;
};

// Parses a configuration document; std::invalid_argument naming the key and what is wrong
// (unknown keys are refused too, so a typo never goes unnoticed).
DaemonConfig configFromJson(const nlohmann::json& doc);
// The largest configuration file taken, and its deepest nesting of brackets.
inline constexpr std::size_t kMaxConfigBytes = 1u << 20;
inline constexpr std::size_t kMaxConfigNesting = 32;
// Reads (libs/core bounded_file: a regular file of at most kMaxConfigBytes, never a FIFO or
// a device) and parses a file; std::runtime_error naming the path.
DaemonConfig loadConfig(const std::filesystem::path& path);
nlohmann::json configToJson(const DaemonConfig& config);

}  // namespace rosa::rosad
