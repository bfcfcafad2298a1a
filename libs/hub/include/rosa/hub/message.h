#pragma once
// A hub message as modules see it: a major and a minor type (rosa/core/message_types.h
// lists the majors), who sent it, whom it was for, and the payload bytes, which the module
// owning the major type defines.

#include <cstdint>
#include <string>
#include <vector>

namespace rosa::hub {

// A module's hub ID. 0 is "none"; the hub gives IDs from 1 up.
using ModuleId = std::uint32_t;
constexpr ModuleId kNoModule = 0;

// How the hub treats a message when a receiver's queue is full.
enum class Delivery : std::uint8_t {
    // Commands: queued up to the receiver's bound; the sender is told when the queue is
    // full or the target is gone. Never silently dropped by the hub.
    Reliable = 0,
    // Telemetry and images: only the newest message per (major, minor, sender) waits for a
    // slow receiver; older ones are replaced and counted as drops.
    LatestOnly = 1,
};

// How the message was addressed.
enum class Routing : std::uint8_t {
    Unicast = 0,    // to one module, by name or ID
    Publish = 1,    // to the subscribers of its major (and minor / sender)
    Broadcast = 2,  // to every registered module but the sender
};

struct Message {
    std::uint16_t major = 0;
    std::uint16_t minor = 0;
    std::string senderName;  // filled in by the hub: a module cannot forge it
    ModuleId senderId = kNoModule;
    std::string targetName;  // unicast only (empty otherwise)
    ModuleId targetId = kNoModule;
    Routing routing = Routing::Unicast;
    Delivery delivery = Delivery::Reliable;
    std::vector<std::uint8_t> payload;

    // The payload as text (bytes copied as they are).
    std::string payloadText() const { return std::string(payload.begin(), payload.end()); }
    static std::vector<std::uint8_t> bytes(const std::string& text) {
        return std::vector<std::uint8_t>(text.begin(), text.end());
    }
};

}  // namespace rosa::hub
