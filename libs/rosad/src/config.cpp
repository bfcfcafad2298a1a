#include "rosa/rosad/config.h"

#include <set>
#include <stdexcept>

#include "rosa/core/bounded_file.h"

namespace rosa::rosad {

using nlohmann::json;

bool DaemonConfig::moduleEnabled(const std::string& module) const {
    const json& section = moduleSection(module);
    return section.value("enabled", true);
}

const json& DaemonConfig::moduleSection(const std::string& module) const {
    static const json empty = json::object();
    const auto it = modules.find(module);
    return it == modules.end() ? empty : *it;
}

namespace {

std::string stringField(const json& doc, const char* key) {
    const json& value = doc.at(key);
    if (!value.is_string()) {
        throw std::invalid_argument(std::string("\"") + key + "\" must be a string");
    }
    return value.get<std::string>();
}

}  // namespace

DaemonConfig configFromJson(const json& doc) {
    if (!doc.is_object()) {
        throw std::invalid_argument("the configuration must be a JSON object");
    }
    static const std::set<std::string> known = {"hub",      "secret_file", "name",   "log_level",
                                                "simulate", "tick_ms",     "modules"};
    for (const auto& item : doc.items()) {
        if (!known.count(item.key())) {
            throw std::invalid_argument("unknown key \"" + item.key() +
                                        "\" (known: hub, secret_file, name, log_level, simulate, "
                                        "tick_ms, modules)");
        }
    }
    DaemonConfig config;
    if (doc.contains("hub")) {
        try {
            config.hub = parseEndpoint(stringField(doc, "hub"));
        } catch (const std::invalid_argument& error) {
            throw std::invalid_argument(std::string("\"hub\": ") + error.what());
        }
    }
    if (doc.contains("secret_file")) {
        config.secretFile = stringField(doc, "secret_file");
    }
    if (doc.contains("name")) {
        config.name = stringField(doc, "name");
    }
    if (doc.contains("log_level")) {
        config.logLevel = stringField(doc, "log_level");
    }
    if (doc.contains("simulate")) {
        if (!doc["simulate"].is_boolean()) {
            throw std::invalid_argument("\"simulate\" must be true or false");
        }
        config.simulate = doc["simulate"].get<bool>();
    }
    if (doc.contains("tick_ms")) {
        const json& tick = doc["tick_ms"];
        // Checked as the number it is (get<int>() would wrap 4294967301 to 5).
        bool ok = false;
        long long ms = 0;
        if (tick.is_number_unsigned()) {
            ok = tick.get<std::uint64_t>() >= 1u && tick.get<std::uint64_t>() <= 20u;
            ms = ok ? tick.get<long long>() : 0;
        } else if (tick.is_number_integer()) {
            ms = tick.get<long long>();
            ok = ms >= 1 && ms <= 20;
        }
        if (!ok) {
            throw std::invalid_argument("\"tick_ms\" must be a whole number 1..20, not " +
                                        tick.dump(-1, ' ', false, json::error_handler_t::replace));
        }
        config.tickPeriod = std::chrono::milliseconds(ms);
    }
    if (doc.contains("modules")) {
        const json& modules = doc["modules"];
        if (!modules.is_object()) {
            throw std::invalid_argument("\"modules\" must be an object of module sections");
        }
        for (const auto& item : modules.items()) {
            if (!item.value().is_object()) {
                throw std::invalid_argument("\"modules." + item.key() + "\" must be an object");
            }
            if (item.value().contains("enabled") && !item.value()["enabled"].is_boolean()) {
                throw std::invalid_argument("\"modules." + item.key() +
                                            ".enabled\" must be true or false");
            }
        }
        config.modules = modules;
    }
    return config;
}

DaemonConfig loadConfig(const std::filesystem::path& path) {
    // Only a regular file, only so large (a symlink to /dev/zero or a FIFO is refused
    // before a byte is read), only so deep.
    std::string text;
    try {
        text = readBoundedFile(path, kMaxConfigBytes);
    } catch (const BoundedFileError& error) {
        throw std::runtime_error(error.what());
    }
    if (bracketNesting(text, true) > kMaxConfigNesting) {
        throw std::runtime_error(path.string() + ": nested more than " +
                                 std::to_string(kMaxConfigNesting) + " levels deep");
    }
    const json doc = json::parse(text, nullptr, false);
    if (doc.is_discarded()) {
        throw std::runtime_error(path.string() + ": not valid JSON");
    }
    try {
        return configFromJson(doc);
    } catch (const std::invalid_argument& error) {
        throw std::runtime_error(path.string() + ": " + error.what());
    }
}

json configToJson(const DaemonConfig& config) {
    return {{"hub", config.hub.toString()},
            {"secret_file", config.secretFile},
            {"name", config.name},
            {"log_level", config.logLevel},
            {"simulate", config.simulate},
            {"tick_ms",
             std::chrono::duration_cast<std::chrono::milliseconds>(config.tickPeriod).count()},
            {"modules", config.modules}};
}

}  // namespace rosa::rosad
