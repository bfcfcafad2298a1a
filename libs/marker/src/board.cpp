#include "rosa/marker/board.h"

namespace rosa::marker {

Reply BoardModel::apply(const Command& command) {
    if (const auto* on = std::get_if<TurnOn>(&command)) {
        // The remembered brightness comes back with the LED (thesis 3.3).
        state_[on->led].on = true;
        return LedReply{on->led, state_[on->led]};
    }
    if (const auto* off = std::get_if<TurnOff>(&command)) {
        state_[off->led].on = false;
        return LedReply{off->led, state_[off->led]};
    }
    if (const auto* set = std::get_if<SetBrightness>(&command)) {
        // Setting a brightness never turns the LED on; the level is remembered.
        state_[set->led].brightness = set->level;
        return LedReply{set->led, state_[set->led]};
    }
    if (std::holds_alternative<QueryStatus>(command)) {
        return StatusReply{state_};
    }
    return IdentityReply{std::string(kIdentity)};
}

Reply BoardModel::applyLine(std::string_view line) {
    const auto decoded = decodeCommand(line);
    if (const auto* error = std::get_if<ErrorCode>(&decoded)) {
        return ErrorReply{*error};
    }
    return apply(std::get<Command>(decoded));
}

}  // namespace rosa::marker
