#pragma once
// Helpers for tests that talk to the simulator over a real pty.

#include <chrono>
#include <string>
#include <thread>

#include "rosa/serial/byte_stream.h"

namespace rosa::ptu::testing {

// Reads from `s` until `text` has been received or `deadline` passed; returns all read.
inline std::string readUntil(serial::ByteStream& s, const std::string& text,
                             std::chrono::milliseconds deadline = std::chrono::milliseconds(3000)) {
    std::string got;
    const auto end = std::chrono::steady_clock::now() + deadline;
    while (got.find(text) == std::string::npos && std::chrono::steady_clock::now() < end) {
        got += s.read(256, std::chrono::milliseconds(20));
    }
    return got;
}

// Waits (bounded) until `condition()` holds.
template <typename Condition>
bool eventually(Condition condition,
                std::chrono::milliseconds deadline = std::chrono::milliseconds(3000)) {
    const auto end = std::chrono::steady_clock::now() + deadline;
    while (std::chrono::steady_clock::now() < end) {
        if (condition())
            return true;
        std::this_thread::yield();
    }
    return condition();
}

}  // namespace rosa::ptu::testing
