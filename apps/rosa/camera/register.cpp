// `rosa vision`: the rover camera's frames from the shell, through the hub, from rosad's
// camera module (docs/camera-protocol.md, docs/operator/rosa-vision.md). Stores N frames
// as <store>/<base><n>.jpg, numbers continuing after those already there.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>

#include "rosa/cli/command.h"
#include "rosa/core/endpoint.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"
#include "rosa/rosa_vision/image_store.h"
#include "rosa/rosad_camera/protocol.h"

namespace rosa::cli {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace cam = rosad_camera;

struct VisionOptions {
    std::string hub = "127.0.0.1:5600";
    std::string secretFile;
    std::string rover = "rosad";
    std::string name;
    std::string store;
    std::string base = "image";
    int count = 1;
    double rateHz = 5;
    double timeout_s = 10;
    bool keepStreaming = false;
};

std::atomic<bool> interrupted{false};
extern "C" void onVisionInterrupt(int) {
    interrupted = true;
}

int runVision(const VisionOptions& o, bool asJson) {
    if (o.secretFile.empty())
        throw UsageError("--secret-file is required");
    if (o.store.empty())
        throw UsageError("--store is required");
    if (o.count < 1)
        throw UsageError("--count must be 1 or more");
    hub::ClientOptions c;
    try {
        c.hub = parseEndpoint(o.hub);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--hub: ") + e.what());
    }
    std::unique_ptr<vision::ImageStore> store;
    try {
        store = std::make_unique<vision::ImageStore>(o.store, o.base);
        cam::validate({o.rateHz, 640, 480, 80});
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    c.secret = hub::readSecretFile(o.secretFile);
    c.moduleName = o.name.empty() ? "rosa-vision-" + std::to_string(::getpid()) : o.name;
    c.autoReconnect = false;
    hub::Client client(c);
    client.connect();
    client.subscribe({msg::CameraImage, std::nullopt, o.rover});
    const auto status = client.send(o.rover, msg::CameraCommand, cam::Start,
                                    hub::Message::bytes(json{{"rate_hz", o.rateHz}}.dump()));
    if (status != hub::SendStatus::Queued)
        throw std::runtime_error("cannot reach the rover daemon '" + o.rover +
                                 "' through the hub: " + hub::toString(status));
    std::signal(SIGINT, onVisionInterrupt);

    json stored = json::array();
    std::vector<double> latencies;
    std::uint64_t dropped = 0;
    std::optional<std::uint64_t> lastSequence;
    std::string failure;
    std::string cameraState;
    auto deadline = std::chrono::steady_clock::now() + fromSeconds(o.timeout_s);
    while (static_cast<int>(stored.size()) < o.count && !interrupted) {
        if (std::chrono::steady_clock::now() > deadline) {
            failure = "no frame from '" + o.rover + "' for " + json(o.timeout_s).dump() + " s" +
                      (cameraState.empty() ? "" : " (camera: " + cameraState + ")");
            break;
        }
        auto m = client.receive({msg::CameraImage, std::nullopt, o.rover}, 100ms);
        if (!m)
            continue;
        if (m->minor == cam::Status) {
            try {
                const auto s = cam::statusFromJson(json::parse(m->payloadText()));
                cameraState = s.state + (s.reason.empty() ? "" : ": " + s.reason);
            } catch (const std::exception&) {
            }
            continue;
        }
        if (m->minor != cam::Frame)
            continue;
        const cam::CameraFrame frame = cam::decodeFrame(m->payload);
        const auto nowUs = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
        const double latencyMs = static_cast<double>(nowUs - frame.header.captureTimeUs) / 1000;
        if (lastSequence && frame.header.sequence > *lastSequence + 1)
            dropped += frame.header.sequence - *lastSequence - 1;
        lastSequence = frame.header.sequence;
        std::string path;
        try {
            path = store->store(frame.jpeg).string();
        } catch (const vision::StoreError& e) {
            failure = e.what();
            break;
        }
        latencies.push_back(latencyMs);
        const auto& p = frame.header.pose;
        json entry{
            {"path", path},
            {"sequence", frame.header.sequence},
            {"capture_time_us", frame.header.captureTimeUs},
            {"width", frame.header.width},
            {"height", frame.header.height},
            {"bytes", frame.jpeg.size()},
            {"latency_ms", std::round(latencyMs * 10) / 10},
            {"pose", p.valid ? json{{"x_mm", p.xMm}, {"y_mm", p.yMm}, {"heading_deg", p.headingDeg}}
                             : json(nullptr)}};
        if (!asJson)
            std::cout << path << "  #" << frame.header.sequence << "  " << frame.header.width << "x"
                      << frame.header.height << "  latency " << entry["latency_ms"].dump()
                      << " ms\n";
        stored.push_back(entry);
        deadline = std::chrono::steady_clock::now() + fromSeconds(o.timeout_s);
    }
    if (!o.keepStreaming)
        client.send(o.rover, msg::CameraCommand, cam::Stop, hub::Message::bytes("{}"));
    client.close();
    std::sort(latencies.begin(), latencies.end());
    const double median = latencies.empty() ? 0 : latencies[latencies.size() / 2];
    if (interrupted && failure.empty())
        failure = "interrupted";
    if (asJson) {
        printJson({{"stored", stored},
                   {"count", stored.size()},
                   {"dropped", dropped},
                   {"median_latency_ms", std::round(median * 10) / 10},
                   {"error", failure.empty() ? json(nullptr) : json(failure)}});
    } else {
        std::cout << stored.size() << " frames stored in " << o.store << ", " << dropped
                  << " dropped on the way, median latency " << std::round(median * 10) / 10
                  << " ms\n";
    }
    if (!failure.empty()) {
        std::cerr << "rosa vision: " << failure << "\n";
        return 1;
    }
    return 0;
}

}  // namespace

void registerCameraCommands(CLI::App& app) {
    auto o = std::make_shared<VisionOptions>();
    CLI::App* cmd = app.add_subcommand(
        "vision",
        "Store N frames of the rover camera, through the hub, as <store>/<base><n>.jpg (numbers "
        "continue after those already there; nothing is overwritten)");
    cmd->add_option("--hub", o->hub, "The hub, HOST:PORT")->capture_default_str();
    cmd->add_option("--secret-file", o->secretFile, "The deployment's hub secret")->required();
    cmd->add_option("--store", o->store, "Folder for the frames")->required();
    cmd->add_option("--base", o->base, "Image name base")->capture_default_str();
    cmd->add_option("--count", o->count, "Frames to store")->capture_default_str();
    cmd->add_option("--rate", o->rateHz, "Frames per second to ask for (0.1..30)")
        ->capture_default_str();
    cmd->add_option("--rover", o->rover, "rosad's module name on the hub")->capture_default_str();
    cmd->add_option("--name", o->name, "This program's module name (default rosa-vision-PID)");
    cmd->add_option("--timeout", o->timeout_s, "Seconds to wait for each frame")
        ->capture_default_str();
    cmd->add_flag("--keep-streaming", o->keepStreaming,
                  "Leave the camera on afterwards (another viewer may be watching)");
    bool* asJson = addJsonFlag(cmd);
    setAction(cmd, [o, asJson] { return runVision(*o, *asJson); });
}

}  // namespace rosa::cli
