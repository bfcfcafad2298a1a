#pragma once
// The ground side of the rover's mobility (rosad's mobility module, docs/mobility.md "Hub
// messages"): the one implementation of its command protocol for the `rosa rover` CLI, the
// Ground Station and the tracker. No Qt.
//
// MobilityClient is the non-blocking core: the caller feeds it the rover's messages
// (handle()) and calls poll() now and then (every 50 ms or so); it numbers the commands,
// sends the keep-alives the rover's watchdog wants, matches the replies to this client's
// commands (ignoring other clients'), times out commands the rover never answers, gives up
// a wait when the hub link or the rover falls silent, and keeps the newest status. What
// happened comes back as Events. All timing is on the injected rosa::Clock.
//
// MobilityLink is the blocking layer over it (the CLI and the tracker): each call waits on
// the hub client for its answer and throws LinkError with the reason.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rosa/core/clock.h"
#include "rosa/hub/client.h"
#include "rosa/mobility_protocol/drive_command.h"
#include "rosa/mobility_protocol/messages.h"
#include "rosa/mobility_protocol/parameters.h"

namespace rosa::mobility_client {

// The rover did not take a command, ended a motion early, or cannot be reached.
class LinkError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

enum class KeepAlives {
    WhileDriving,  // from a drive command until its motion ends (the CLI, the tracker)
    Always,        // whenever the hub link is up (the Ground Station: the operator drives)
};

struct ClientOptions {
    std::string rover = "rosad";                      // rosad's module name on the hub
    Duration replyTimeout = std::chrono::seconds(3);  // Accepted/Refused must come by then
    Duration keepAlivePeriod = mobility::protocol::kKeepAlivePeriod;
    KeepAlives keepAlives = KeepAlives::WhileDriving;
    // While a motion runs: the rover daemon silent this long (it publishes its status every
    // 100 ms) ends the wait; so does the hub link down for longer than hubLostGrace, or
    // keep-alives refused by a full queue for longer than queueFullGrace.
    Duration roverSilence = std::chrono::seconds(6);
    Duration hubLostGrace = std::chrono::seconds(3);
    Duration queueFullGrace = std::chrono::seconds(2);
};

struct Event {
    enum class Kind {
        Accepted,     // reply: the command was taken
        Refused,      // reply: not taken; `reason` is the daemon's
        Done,         // reply: a motion ended as asked; `reason` says how
        Stopped,      // reply: a motion ended early; `reason` (operator, watchdog, ...)
        Config,       // reply to get_config: config()
        NoAnswer,     // no Accepted/Refused within replyTimeout; the command is forgotten
        LinkLost,     // a motion's wait given up: `reason` (hub down, rover silent, ...)
        OtherClient,  // a reply to another client's command (`to` names it)
    };
    Kind kind = Kind::Accepted;
    std::uint64_t commandId = 0;
    std::string command;  // "drive", "stop", ...
    std::string reason;
    std::string to;                   // the client a reply was for
    Kind otherKind = Kind::Accepted;  // OtherClient: which reply it was
};
const char* toString(Event::Kind kind);

class MobilityClient {
  public:
    // `hub` and `clock` must outlive the client.
    MobilityClient(hub::Client& hub, const Clock& clock, ClientOptions options = {});

    // The rover's publications (MobilityReply, MobilityStatus), from this rover only.
    hub::Filter filter() const { return {std::nullopt, std::nullopt, options_.rover}; }
    // Subscribes the hub client to both (replayed by it after a reconnect).
    bool subscribe();

    // Each sends one command and returns its command id. LinkError when the hub does not
    // take it for the rover (no such module, link down, ...).
    std::uint64_t start();
    std::uint64_t stop();  // handled by the rover the moment it reads it
    std::uint64_t drive(const mobility::DriveCommand& command);
    std::uint64_t drive(const nlohmann::json& command);  // a DriveCommand's JSON
    std::uint64_t setParameters(const mobility::MobilityParameters& parameters);
    std::uint64_t setAccelerations(const mobility::AccelerationSettings& accelerations);
    std::uint64_t getConfig();
    std::uint64_t setPose(const mobility::Pose& pose);
    // The operator accepts a re-localization: the next fix from one of rosad's fix_sources
    // is taken however far it jumps from odometry (docs/mobility.md, "Fix gate").
    std::uint64_t relocalize();
    std::uint64_t send(std::uint16_t minor, nlohmann::json body);

    // One message from the rover (anything else is ignored). False when it was not a
    // well-formed status or reply of this rover's (ignored: not this client's to judge).
    bool handle(const hub::Message& message);
    // Sends the keep-alives that are due, times out unanswered commands and gives up the
    // wait for a motion whose link is gone.
    void poll();
    // What happened since the last call, oldest first.
    std::vector<Event> takeEvents();

    // A keep-alive now (counted in keepAlivesSent()); the hub's answer.
    hub::SendStatus keepAlive();
    std::uint64_t keepAlivesSent() const { return keepAlivesSent_; }
    // A drive of this client whose motion has not ended (keep-alives go out meanwhile).
    bool driving() const { return !motions_.empty(); }
    bool awaitingAnswer(std::uint64_t id) const { return pending_.count(id) != 0; }

    const std::optional<mobility::protocol::Status>& status() const { return status_; }
    const std::optional<nlohmann::json>& statusDocument() const { return statusDocument_; }
    // When the last status came (the client's clock); empty before the first.
    std::optional<TimePoint> statusTime() const { return statusTime_; }
    const std::optional<mobility::protocol::RoverConfig>& config() const { return config_; }
    const ClientOptions& options() const { return options_; }
    const std::string& rover() const { return options_.rover; }
    hub::Client& hub() { return hub_; }
    const Clock& clock() const { return clock_; }

  private:
    struct Pending {
        std::uint16_t minor;
        TimePoint deadline;
    };
    void onReply(std::uint16_t minor, const nlohmann::json& body);
    void checkMotionLink(TimePoint now);
    void giveUpMotions(const std::string& reason);

    hub::Client& hub_;
    const Clock& clock_;
    ClientOptions options_;
    std::uint64_t nextId_ = 1;
    std::map<std::uint64_t, Pending> pending_;    // sent, no Accepted/Refused yet
    std::map<std::uint64_t, TimePoint> motions_;  // drives accepted (or sent), not ended
    std::deque<Event> events_;
    std::optional<TimePoint> nextKeepAlive_;
    std::optional<TimePoint> queueFullSince_;
    std::optional<TimePoint> hubDownSince_;
    TimePoint lastHeard_;
    std::uint64_t keepAlivesSent_ = 0;
    std::optional<mobility::protocol::Status> status_;
    std::optional<nlohmann::json> statusDocument_;
    std::optional<TimePoint> statusTime_;
    std::optional<mobility::protocol::RoverConfig> config_;
};

// The blocking calls the CLI and the tracker make (the same API as the tracker's former
// rosa::tracking::MobilityLink). Each waits on the hub client, `timeout` for an answer.
class MobilityLink {
  public:
    MobilityLink(hub::Client& hub, std::string rover = "rosad",
                 Clock& clock = SteadyClock::instance(),
                 Duration timeout = std::chrono::seconds(3));
    MobilityLink(hub::Client& hub, const Clock& clock, ClientOptions options);

    // Waits for Accepted; LinkError with the daemon's reason when refused, or on no answer.
    void start();
    // Sends a stop and returns (the rover handles it the moment it reads it).
    void stop();
    // As stop(), then waits for the rover to accept it.
    void stopAccepted();
    // Arms rosad's re-localization (MobilityClient::relocalize) and waits for Accepted.
    void relocalize();
    // Sends a drive command and waits for its end, keep-alives going out meanwhile.
    // Returns the daemon's reason; LinkError when refused, stopped early, when the link or
    // the rover falls silent, or (after telling the rover to stop) when `limit` passes.
    std::string drive(const nlohmann::json& command, Duration limit);
    // Sends a drive and returns its id once accepted (no keep-alives follow: the rover's
    // watchdog stops it about a second later unless someone sends them).
    std::uint64_t driveAccepted(const nlohmann::json& command);
    // Waits for the end of the accepted drive `id` (as drive()). `interrupted` is asked
    // every 50 ms: when it says true the rover is told to stop and LinkError says so.
    std::string waitMotionEnd(std::uint64_t id, Duration limit,
                              const std::function<bool()>& interrupted = {});
    void keepAlive() { client_.keepAlive(); }
    // The newest status report (pose in the site frame), waiting up to `timeout`.
    std::optional<nlohmann::json> status(Duration timeout);

    MobilityClient& client() { return client_; }

  private:
    // Reads the rover's messages for up to `timeout` (the client's clock) until `done`.
    template <typename Done>
    bool pump(Duration timeout, Done done);
    void accepted(std::uint64_t id, const char* what);

    MobilityClient client_;
    std::deque<Event> events_;
};

}  // namespace rosa::mobility_client
