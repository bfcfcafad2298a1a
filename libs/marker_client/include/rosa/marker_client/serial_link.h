#pragma once
// The marker board on a serial port of this machine: the driver (rosa::marker::MarkerBoard)
// on a BoardWorker thread, so that queued requests never wait on the 2400 baud line.

#include <chrono>
#include <memory>
#include <string>

#include "rosa/marker/worker.h"
#include "rosa/marker_client/link.h"

namespace rosa::marker_client {

struct SerialLinkOptions {
    std::string port;  // "/dev/ttyUSB0", "/tmp/marker"
    int baud = marker::kBaud;
    marker::DriverOptions driver;
    // The board is asked for its state this often, and reported every time (a sign of life).
    Duration statusPeriod = std::chrono::seconds(1);
    Duration timeout = std::chrono::seconds(3);  // a blocking command's confirmation
    // Opens the board; the default opens `port` at `baud`. Tests give their own stream.
    marker::BoardWorker::Opener opener;
};

class SerialMarkerLink final : public MarkerLink {
  public:
    // `clock` times the status polls and the reopening of a lost port.
    explicit SerialMarkerLink(SerialLinkOptions options, Clock& clock = SteadyClock::instance());
    ~SerialMarkerLink() override;

    // Opens the port and checks that a marker board answers (at once, not on the worker, so
    // a wrong port or baud shows here); its state is the first news. LinkError otherwise.
    void open() override;
    void close() override;
    std::string location() const override { return options_.port; }
    Duration statePeriod() const override { return options_.statusPeriod; }
    std::string silenceHint() const override;

  protected:
    void apply(rosa::Led led, bool on, std::optional<int> brightness) override;
    void send(const marker::BoardRequest& request) override;

  private:
    SerialLinkOptions options_;
    Clock& clock_;
    std::mutex handOver_;  // the worker's events, handed over to the queue in order
    std::unique_ptr<marker::BoardWorker> worker_;
};

}  // namespace rosa::marker_client
