#pragma once
// A hub peer on a plain blocking socket that speaks the wire protocol frame by frame, for
// tests and the benchmark: it can send garbage, stop mid-frame, replay a handshake, or
// register and subscribe and then never read (a stalled subscriber).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"
#include "rosa/hub/protocol.h"

namespace rosa::hub {

class RawPeer {
  public:
    // Connects (throws std::runtime_error). A non-zero receiveBuffer shrinks SO_RCVBUF.
    explicit RawPeer(const Endpoint& hub, int receiveBuffer = 0);
    ~RawPeer();
    RawPeer(const RawPeer&) = delete;
    RawPeer& operator=(const RawPeer&) = delete;

    void sendBytes(const std::vector<std::uint8_t>& bytes);
    void sendFrame(wire::FrameType type, const std::vector<std::uint8_t>& body);
    // The next frame, or empty on time-out or when the hub closed the connection.
    std::optional<wire::Frame> readFrame(Duration timeout);
    // True once the hub has closed the connection (read returns 0 or an error) in time.
    bool waitClosed(Duration timeout);
    // Runs the client side of the handshake; `sent` receives the frames written.
    bool authenticate(const std::string& secret,
                      std::vector<std::vector<std::uint8_t>>* sent = nullptr);
    // Registers (reclaiming `reclaimId` with the token given as hex, if any); returns the
    // ID, or 0 with the hub's Error text in `error`.
    ModuleId registerAs(const std::string& name, std::string* error = nullptr,
                        ModuleId reclaimId = kNoModule, const std::string& tokenHex = "");
    // Subscribes and waits for the hub's Ack.
    bool subscribe(const Subscription& subscription);
    void close();
    int fd() const { return fd_; }

  private:
    int fd_ = -1;
    wire::FrameDecoder decoder_{0xFFFFFFFFu};
    std::uint32_t nextRequest_ = 1;
};

}  // namespace rosa::hub
