#pragma once
// The vocabulary the hub's wire codec, its server and its client share: subscriptions,
// services, the module list and the fate of a unicast. No sockets, no client API.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rosa/hub/message.h"

namespace rosa::hub {

struct Subscription {
    std::uint16_t major = 0;
    std::optional<std::uint16_t> minor;  // any minor when empty
    std::string sender;                  // any sender when empty
    bool operator==(const Subscription& other) const {
        return major == other.major && minor == other.minor && sender == other.sender;
    }
};

// A service a module offers to (Provides) or takes from (Accepts) the others, named by the
// message type that carries it.
struct Service {
    enum class Role : std::uint8_t { Provides = 0, Accepts = 1 };
    std::uint16_t major = 0;
    std::uint16_t minor = 0;
    Role role = Role::Provides;
    std::string description;
    bool operator==(const Service& other) const {
        return major == other.major && minor == other.minor && role == other.role &&
               description == other.description;
    }
};

struct ModuleInfo {
    ModuleId id = kNoModule;
    std::string name;
    std::vector<Service> services;
};

// The hub's answer to a unicast send.
enum class SendStatus : std::uint8_t {
    Queued = 0,        // in the target's queue (Reliable) or its latest-only slot
    QueueFull = 1,     // the target's reliable queue is at its bound: not queued
    NoSuchTarget = 2,  // no live module has that name or ID
    NotConnected = 3,  // this client has no link to the hub right now
    Timeout = 4,       // the hub did not answer within requestTimeout
};
const char* toString(SendStatus status);

}  // namespace rosa::hub
