#pragma once
// The tracker's links to the rover's services through the hub: the marker board (rosad's
// marker module, docs/marker-protocol.md "Through the hub") and the tracks (rosad's
// mobility module, docs/mobility.md). Blocking calls with time-outs, on one hub client.

#include <chrono>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/core/led.h"
#include "rosa/hub/client.h"

namespace rosa::tracking {

class LinkError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The marker board as the tracker drives it: one LED at a time, confirmed by the board.
class MarkerLink {
  public:
    virtual ~MarkerLink() = default;
    // Returns once the board confirmed; LinkError with the reason otherwise.
    virtual void setLed(rosa::Led led, bool on, int brightness) = 0;
    void allOff();
};

class HubMarkerLink final : public MarkerLink {
  public:
    HubMarkerLink(hub::Client& hub, std::string rover = "rosad",
                  Duration timeout = std::chrono::seconds(3));
    void setLed(rosa::Led led, bool on, int brightness) override;

  private:
    hub::Client& hub_;
    std::string rover_;
    Duration timeout_;
    std::uint64_t nextId_ = 1;
};

// The rover's tracks: start, drive a mode and wait for the motion to end (keep-alives sent
// meanwhile, as the watchdog wants), stop.
class MobilityLink {
  public:
    MobilityLink(hub::Client& hub, std::string rover = "rosad",
                 Clock& clock = SteadyClock::instance(),
                 Duration timeout = std::chrono::seconds(3));
    void start();
    void stop();
    // Sends a drive command (a DriveCommand's JSON) and waits for its end. Returns the
    // daemon's reason; LinkError when refused, stopped early, or silent for `timeout` while
    // the hub link is down.
    std::string drive(const nlohmann::json& command, Duration limit);
    void keepAlive();
    // The newest status report (pose in the site frame), waiting up to `timeout`.
    std::optional<nlohmann::json> status(Duration timeout);

  private:
    std::uint64_t send(std::uint16_t minor, nlohmann::json body);
    // The reply to `id` among `minors`; empty on time-out.
    std::optional<std::pair<std::uint16_t, nlohmann::json>> waitReply(
        std::uint64_t id, std::initializer_list<std::uint16_t> minors, Duration timeout,
        bool keepAlives);
    void accepted(std::uint16_t minor, const nlohmann::json& body);

    hub::Client& hub_;
    std::string rover_;
    Clock& clock_;
    Duration timeout_;
    std::uint64_t nextId_ = 1;
};

}  // namespace rosa::tracking
