#pragma once
// The marker board through the hub: MarkerCommand requests to rosad's marker module, its
// MarkerState results and publications back (docs/marker-protocol.md, "Through the hub").
// The one implementation of that protocol on the ground.

#include <chrono>
#include <memory>
#include <string>

#include "rosa/core/endpoint.h"
#include "rosa/hub/client.h"
#include "rosa/marker_client/link.h"

namespace rosa::marker_client {

// A link that joins the hub itself (Marker Control).
struct HubLinkOptions {
    Endpoint hub{"127.0.0.1", 5600};
    std::string secretFile;  // the deployment's secret (16 bytes or more, mode 600)
    std::string moduleName = "marker-control";
    std::string rover = "rosad";  // the module that drives the board; empty: discovered
    Duration timeout = std::chrono::seconds(3);  // a blocking command's confirmation
};

class HubMarkerLink final : public MarkerLink {
  public:
    // Over a client the caller connected and keeps (and may share with other links).
    // Blocking commands need no open(); open() subscribes to the board's state.
    HubMarkerLink(hub::Client& hub, std::string rover = "rosad",
                  Duration timeout = std::chrono::seconds(3));
    // Joins the hub at open() with a client of its own.
    explicit HubMarkerLink(HubLinkOptions options);
    ~HubMarkerLink() override;

    // Joins the hub (own client), finds the module (by name, or by its MarkerCommand
    // service), subscribes to its MarkerState and asks it for the board's state.
    void open() override;
    void close() override;
    std::string location() const override;
    std::string answerer() const override { return rover_; }
    std::string silenceHint() const override;

  protected:
    void apply(rosa::Led led, bool on, std::optional<int> brightness) override;
    void send(const marker::BoardRequest& request) override;
    void collect(LinkNews& news) override;

  private:
    void sendRequest(const marker::BoardRequest& request);
    void noteBoardPort(const marker::BoardEvent& event);

    std::optional<HubLinkOptions> options_;  // set when the link has its own client
    std::unique_ptr<hub::Client> owned_;
    hub::Client* hub_ = nullptr;
    std::string rover_;
    Duration timeout_;
    bool watching_ = false;  // eventFd() follows the client's
    std::string boardPort_;  // where rosad says the board is, once it said so
};

}  // namespace rosa::marker_client
