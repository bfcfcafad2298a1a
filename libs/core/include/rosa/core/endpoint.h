#pragma once

#include <cstdint>
#include <string>

namespace rosa {

// "HOST:PORT" as given on command lines ("127.0.0.1:5600", "localhost:0", "[::1]:5600").
struct Endpoint {
    std::string host;
    std::uint16_t port = 0;
    std::string toString() const;
};

// Throws std::invalid_argument naming the text and what is wrong with it.
Endpoint parseEndpoint(const std::string& text);

}  // namespace rosa
