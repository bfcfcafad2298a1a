#pragma once
// A hub on loopback with a module on it that plays rosad's camera module: it hears the
// camera commands and publishes the frames (any sequence, any payload) a test chooses.
// For the tests of the camera's ground side (tests/camera_client, tests/rosa_vision_control).

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "rosa/camera_protocol/protocol.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"

namespace rosa::testing {

class FakeCamera {
  public:
    static constexpr const char* kSecret = "fake-camera-test-secret-0123456789";
    static constexpr const char* kName = "fake-rover";

    FakeCamera() {
        hub::ServerOptions options;
        options.listen = {"127.0.0.1", 0};
        options.secret = kSecret;
        server_ = std::make_unique<hub::Server>(options);
        server_->start();
        module_ = connect(kName);
        if (!module_->subscribe({msg::CameraCommand, std::nullopt, ""}))
            throw std::runtime_error("fake camera: the hub did not confirm its subscription");
    }

    std::uint16_t port() const { return server_->port(); }
    // Another module on the same hub (the viewer under test).
    std::unique_ptr<hub::Client> connect(const std::string& name) const {
        hub::ClientOptions c;
        c.hub = {"127.0.0.1", server_->port()};
        c.secret = kSecret;
        c.moduleName = name;
        auto client = std::make_unique<hub::Client>(c);
        client->connect();
        return client;
    }
    // The camera module's own hub client: commands arrive here.
    hub::Client& module() { return *module_; }

    // Publishes a well-formed frame with this sequence, captured now, reliably (so a test
    // sees each one).
    bool publishFrame(std::uint64_t sequence) {
        camera_protocol::FrameHeader header;
        header.sequence = sequence;
        header.captureTimeUs = std::chrono::duration_cast<std::chrono::microseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
        header.width = 4;
        header.height = 4;
        header.quality = 80;
        return publish(camera_protocol::Frame,
                       camera_protocol::encodeFrame(header, {0xFF, 0xD8, 0xFF, 0xD9}));
    }
    bool publish(std::uint16_t minor, std::vector<std::uint8_t> payload) {
        return module_->publish(msg::CameraImage, minor, std::move(payload),
                                hub::Delivery::Reliable);
    }

  private:
    std::unique_ptr<hub::Server> server_;
    std::unique_ptr<hub::Client> module_;
};

}  // namespace rosa::testing
