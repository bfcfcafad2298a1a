#pragma once
// rosad's camera module (docs/camera-protocol.md, docs/rosad.md): turns the rover's camera
// on and off on CameraCommand, and while it is on captures, compresses (JPEG) and
// publishes frames as CameraImage/Frame at the asked rate, latest-only, each with its
// capture time, sequence number and the rover's odometry pose; its state goes out as
// CameraImage/Status every status period and on every change. A capture thread does the
// work, so rosad's loop never waits on the camera; a camera that fails is reported and
// reopened every retry period. Config section:
//   "camera": {"enabled": true, "device": 0, "width": 640, "height": 480, "quality": 80,
//              "rate_hz": 5, "autostart": false, "retry_ms": 1000, "status_period_ms": 1000}
// With --sim the camera is the simulated rover camera over the shared --sim world.

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "rosa/core/endpoint.h"
#include "rosa/rosad/module.h"
#include "rosa/rosad_camera/frame_source.h"

namespace rosa::rosad_camera {

struct CameraModuleOptions {
    // The odometry: the module listens to the MobilityStatus that `roverName` (rosad's own
    // name; the hub does not echo a module's publications to itself) publishes, on a
    // second hub connection named roverName + ".camera". An empty secret: no odometry,
    // frames go out with their pose marked invalid.
    Endpoint hub{"127.0.0.1", 5600};
    std::string secret;
    std::string roverName = "rosad";
    // Empty: the configured V4L2 device, or the simulated camera with --sim.
    SourceFactory source;
};

std::unique_ptr<rosad::Module> makeCameraModule(CameraModuleOptions options = {});
// The section's checks of start(), without a camera: std::invalid_argument naming the key.
void checkCameraConfig(const nlohmann::json& section);

}  // namespace rosa::rosad_camera
