#pragma once
// The ground side of the rover camera (rosad's camera module, docs/camera-protocol.md): the
// one implementation of its hub commands and of reading what it publishes, for ROSA Vision
// and `rosa vision` alike. No Qt: an event loop feeds it messages through handle(), a
// program that may block calls receive().

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "rosa/camera_protocol/protocol.h"
#include "rosa/core/clock.h"
#include "rosa/hub/client.h"

namespace rosa::camera_client {

using camera_protocol::CameraFrame;
using camera_protocol::CameraStatus;

// A command the hub did not take for the rover (no such module, the link is down, ...).
class CameraLinkError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// What the stream delivered since the last start().
struct StreamStats {
    std::uint64_t framesReceived = 0;
    // Frames the module sent that never came: gaps in its sequence (it never resets it).
    std::uint64_t dropped = 0;
    std::optional<std::uint64_t> lastSequence;
    // The last frame's age when it came: the rover's capture time to this machine's wall
    // clock (both are wall clocks; their offset is part of the figure).
    std::optional<double> latencyMs;
};

// What one message from the camera module was. std::monostate: not the camera's (another
// major or minor), or a frame that came while not receiving.
using CameraEvent = std::variant<std::monostate, CameraFrame, CameraStatus>;

class CameraClient {
  public:
    // `hub` must outlive the client. `rover`: rosad's module name on the hub.
    CameraClient(hub::Client& hub, std::string rover);

    // The camera module's publications, from this rover only.
    hub::Filter filter() const;
    // Subscribes the hub client to filter(); the hub client replays it after a reconnect.
    // False when the hub did not confirm in time (still remembered).
    bool subscribe();

    // Asks for frames at `rateHz` (0.1..30; std::invalid_argument otherwise). The stream
    // figures start again, unless already receiving (a new rate, or asking again after a
    // reconnect, keeps them). CameraLinkError when the hub does not take the command.
    void start(double rateHz);
    // Turns the rover's camera off, for every viewer (there is one camera).
    void stop();
    // Asks the module to publish its Status now.
    void queryStatus();
    bool receiving() const { return receiving_; }

    // Reads one message of filter(): a frame updates stats(); a status is returned as
    // read. camera_protocol::FrameError or std::invalid_argument (an unreadable status) say
    // what was wrong with the payload; the figures are left as they were.
    CameraEvent handle(const hub::Message& message);
    // Blocks up to `timeout` for the next message of filter() and handles it; monostate on
    // time-out.
    CameraEvent receive(Duration timeout);

    const StreamStats& stats() const { return stats_; }
    const std::string& rover() const { return rover_; }

  private:
    void send(std::uint16_t minor, const nlohmann::json& body);

    hub::Client& hub_;
    std::string rover_;
    bool receiving_ = false;
    StreamStats stats_;
};

}  // namespace rosa::camera_client
