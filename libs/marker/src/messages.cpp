#include "rosa/marker/messages.h"

#include <stdexcept>

namespace rosa::marker {

using nlohmann::json;

json ledsToJson(const BoardState& state) {
    json leds = json::object();
    for (Led led : kAllLeds) {
        leds[std::string(ledName(led))] = {{"on", state[led].on},
                                           {"brightness", state[led].brightness}};
    }
    return leds;
}

BoardState ledsFromJson(const json& leds) {
    if (!leds.is_object()) {
        throw std::invalid_argument("\"leds\" is not an object");
    }
    BoardState state;
    for (Led led : kAllLeds) {
        const std::string name(ledName(led));
        const auto it = leds.find(name);
        if (it == leds.end() || !it->is_object()) {
            throw std::invalid_argument("\"leds\" has no object \"" + name + "\"");
        }
        const auto on = it->find("on");
        const auto brightness = it->find("brightness");
        if (on == it->end() || !on->is_boolean()) {
            throw std::invalid_argument("\"leds." + name + ".on\" is missing or not true/false");
        }
        if (brightness == it->end() || !brightness->is_number_integer() ||
            brightness->get<int>() < kMinBrightness || brightness->get<int>() > kMaxBrightness) {
            throw std::invalid_argument("\"leds." + name +
                                        ".brightness\" is missing or not a whole number 0..255");
        }
        state[led] = LedState{on->get<bool>(), brightness->get<int>()};
    }
    return state;
}

namespace {

json parseObject(const std::string& payload, const char* what) {
    if (payload.empty()) {
        return json::object();
    }
    json doc = json::parse(payload, nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) {
        throw std::invalid_argument(std::string(what) + " payload is not a JSON object");
    }
    return doc;
}

std::uint64_t idOf(const json& doc) {
    const auto it = doc.find("id");
    if (it == doc.end()) {
        return 0;
    }
    if (!it->is_number_unsigned()) {
        throw std::invalid_argument("\"id\" is not a non-negative whole number");
    }
    return it->get<std::uint64_t>();
}

}  // namespace

BoardRequest parseBoardRequest(std::uint16_t minor, const std::string& payload) {
    BoardRequest request;
    if (minor == kQueryBoard) {
        request.kind = BoardRequest::Kind::Query;
        request.id = idOf(parseObject(payload, "marker query"));
        return request;
    }
    if (minor != kSetLed) {
        throw std::invalid_argument("unknown marker command minor type " + std::to_string(minor) +
                                    " (1: set LED, 2: query)");
    }
    const json doc = parseObject(payload, "marker set-LED");
    request.kind = BoardRequest::Kind::Set;
    request.id = idOf(doc);
    const auto led = doc.find("led");
    if (led == doc.end() || !led->is_string()) {
        throw std::invalid_argument("marker set-LED: \"led\" (rear, middle or front) is missing");
    }
    request.led = parseLedName(led->get<std::string>());
    if (const auto on = doc.find("on"); on != doc.end()) {
        if (!on->is_boolean()) {
            throw std::invalid_argument("marker set-LED: \"on\" is not true/false");
        }
        request.on = on->get<bool>();
    }
    if (const auto level = doc.find("brightness"); level != doc.end()) {
        if (!level->is_number_integer() || level->get<long long>() < kMinBrightness ||
            level->get<long long>() > kMaxBrightness) {
            throw std::invalid_argument(
                "marker set-LED: \"brightness\" is not a whole number 0..255");
        }
        request.brightness = level->get<int>();
    }
    if (!request.on && !request.brightness) {
        throw std::invalid_argument("marker set-LED: neither \"on\" nor \"brightness\" given");
    }
    return request;
}

std::string encodeBoardRequest(const BoardRequest& request) {
    json doc = {{"id", request.id}};
    if (request.kind == BoardRequest::Kind::Set) {
        doc["led"] = std::string(ledName(request.led));
        if (request.brightness) {
            doc["brightness"] = *request.brightness;
        }
        if (request.on) {
            doc["on"] = *request.on;
        }
    }
    return doc.dump();
}

std::string encodeBoardEvent(const BoardEvent& event) {
    json doc;
    if (event.kind == BoardEvent::Kind::Result) {
        doc["id"] = event.id;
        doc["ok"] = event.ok;
        if (!event.ok) {
            doc["error"] = event.error;
        }
    } else if (!event.error.empty()) {
        doc["error"] = event.error;
    }
    doc["board"] = event.boardOk ? "ok" : "lost";
    doc["port"] = event.port;
    if (event.boardOk) {
        doc["leds"] = ledsToJson(event.leds);
    }
    return doc.dump();
}

BoardEvent parseBoardEvent(std::uint16_t minor, const std::string& payload) {
    if (minor != kBoardState && minor != kCommandResult) {
        throw std::invalid_argument("unknown marker state minor type " + std::to_string(minor));
    }
    const json doc = parseObject(payload, "marker state");
    BoardEvent event;
    event.kind = minor == kCommandResult ? BoardEvent::Kind::Result : BoardEvent::Kind::State;
    if (event.kind == BoardEvent::Kind::Result) {
        event.id = idOf(doc);
        event.ok = doc.value("ok", false);
    }
    event.error = doc.value("error", std::string());
    event.boardOk = doc.value("board", std::string()) == "ok";
    event.port = doc.value("port", std::string());
    if (event.boardOk) {
        const auto leds = doc.find("leds");
        if (leds == doc.end()) {
            throw std::invalid_argument("marker state: \"leds\" is missing");
        }
        event.leds = ledsFromJson(*leds);
    }
    return event;
}

}  // namespace rosa::marker
