#pragma once
// The marker board's behaviour, without I/O: what its microcontroller does with each
// command (thesis 3.3). The simulator feeds it the lines it receives.

#include <string_view>

#include "rosa/marker/protocol.h"

namespace rosa::marker {

class BoardModel {
  public:
    // Power-up: every LED off, brightness 0.
    BoardModel() = default;

    // Carries out one command and returns the board's reply.
    Reply apply(const Command& command);
    // Decodes one received line (CR removed) and carries it out; a line the protocol
    // refuses gets its error reply and changes nothing.
    Reply applyLine(std::string_view line);

    const BoardState& state() const { return state_; }

  private:
    BoardState state_;
};

}  // namespace rosa::marker
