#pragma once
// Small POSIX socket helpers shared by the hub server, the client and the raw test peer.

#include <cstdint>
#include <string>

#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"

namespace rosa::hub::detail {

// A TCP listening socket bound to `endpoint` (non-blocking). Throws naming the address.
int listenTcp(const Endpoint& endpoint);
std::uint16_t boundPort(int fd);
// Connects within `timeout`; returns a blocking socket or throws std::runtime_error.
int connectTcp(const Endpoint& endpoint, Duration timeout);
void setNonBlocking(int fd, bool on);
void setNoDelay(int fd);
std::string peerName(int fd);
void closeFd(int& fd);

}  // namespace rosa::hub::detail
