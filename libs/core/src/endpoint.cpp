#include "rosa/core/endpoint.h"

#include <stdexcept>

namespace rosa {

std::string Endpoint::toString() const {
    const bool v6 = host.find(':') != std::string::npos;
    return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

Endpoint parseEndpoint(const std::string& text) {
    const auto bad = [&](const std::string& why) {
        return std::invalid_argument("bad address '" + text + "': " + why +
                                     " (expected HOST:PORT)");
    };
    const auto colon = text.rfind(':');
    if (colon == std::string::npos)
        throw bad("no port");
    std::string host = text.substr(0, colon);
    const std::string port = text.substr(colon + 1);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
        host = host.substr(1, host.size() - 2);
    }
    if (host.empty())
        throw bad("no host");
    if (port.empty() || port.size() > 5 ||
        port.find_first_not_of("0123456789") != std::string::npos) {
        throw bad("port is not a number");
    }
    const unsigned long value = std::stoul(port);
    if (value > 65535)
        throw bad("port above 65535");
    return Endpoint{host, static_cast<std::uint16_t>(value)};
}

}  // namespace rosa
