#pragma once
// The tracker's links to the rover's services through the hub: the marker board (rosad's
// marker module, docs/marker-protocol.md "Through the hub") and the tracks (rosad's
// mobility module, docs/mobility.md). Blocking calls with time-outs, on one hub client.

#include <array>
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
// Each board command costs its bytes on the 2400-baud line (docs/marker-protocol.md), so
// an LED already as asked is not commanded again, and a level the board already holds is
// not sent again (the board keeps an LED's level while it is off).
class MarkerLink {
  public:
    virtual ~MarkerLink() = default;
    // `brightness` < 0: keep the level. Returns once the board confirmed; LinkError with the
    // reason otherwise.
    void setLed(rosa::Led led, bool on, int brightness);
    void allOff();
    // Bytes sent and received on the board's serial line so far (commands and replies).
    std::uint64_t lineBytes() const { return lineBytes_; }
    std::uint64_t boardCommands() const { return boardCommands_; }
    // Forget what the board is believed to hold (after a reconnect, or another controller).
    void forget() { known_ = {}; }

  protected:
    // Carries out the change on the board: the level first (when given), then on or off.
    virtual void apply(rosa::Led led, bool on, std::optional<int> brightness) = 0;

  private:
    struct Known {
        std::optional<bool> on;
        std::optional<int> brightness;
    };
    std::array<Known, 3> known_{};
    std::uint64_t lineBytes_ = 0;
    std::uint64_t boardCommands_ = 0;
};

class HubMarkerLink final : public MarkerLink {
  public:
    HubMarkerLink(hub::Client& hub, std::string rover = "rosad",
                  Duration timeout = std::chrono::seconds(3));

  protected:
    void apply(rosa::Led led, bool on, std::optional<int> brightness) override;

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
