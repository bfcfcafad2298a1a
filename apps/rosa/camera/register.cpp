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
#include <variant>

#include "rosa/camera_client/camera_client.h"
#include "rosa/camera_client/image_store.h"
#include "rosa/camera_protocol/protocol.h"
#include "rosa/cli/command.h"
#include "rosa/core/endpoint.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"

namespace rosa::cli {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace cam = camera_protocol;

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
    std::unique_ptr<camera_client::ImageStore> store;
    try {
        store = std::make_unique<camera_client::ImageStore>(o.store, o.base);
        cam::validate({o.rateHz, 640, 480, 80});
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    // At start: the numbers to continue from, and the temporaries a run killed mid-write
    // (kill -9) left behind removed (only ours, only orphans: camera_client/image_store.h).
    store->nextNumber();
    if (const std::size_t leftovers = store->leftoversRemoved())
        std::cerr << "rosa vision: removed " << leftovers
                  << " temporary file(s) an earlier run left in " << o.store << "\n";
    c.secret = hub::readSecretFile(o.secretFile);
    c.moduleName = o.name.empty() ? "rosa-vision-" + std::to_string(::getpid()) : o.name;
    c.autoReconnect = false;
    hub::Client client(c);
    client.connect();
    camera_client::CameraClient camera(client, o.rover);
    camera.subscribe();
    camera.start(o.rateHz);
    std::signal(SIGINT, onVisionInterrupt);

    json stored = json::array();
    std::vector<double> latencies;
    std::string failure;
    std::string cameraState;
    auto deadline = std::chrono::steady_clock::now() + fromSeconds(o.timeout_s);
    while (static_cast<int>(stored.size()) < o.count && !interrupted) {
        if (std::chrono::steady_clock::now() > deadline) {
            failure = "no frame from '" + o.rover + "' for " + json(o.timeout_s).dump() + " s" +
                      (cameraState.empty() ? "" : " (camera: " + cameraState + ")");
            break;
        }
        camera_client::CameraEvent event;
        try {
            event = camera.receive(100ms);
        } catch (const std::invalid_argument& e) {
            std::cerr << "rosa vision: skipped an unreadable message from '" << o.rover
                      << "': " << e.what() << "\n";
            continue;
        }
        if (const auto* status = std::get_if<camera_client::CameraStatus>(&event)) {
            cameraState = status->state + (status->reason.empty() ? "" : ": " + status->reason);
            continue;
        }
        const auto* frame = std::get_if<camera_client::CameraFrame>(&event);
        if (!frame)
            continue;
        const double latencyMs = camera.stats().latencyMs.value_or(0);
        std::string path;
        try {
            path = store->store(frame->jpeg).string();
        } catch (const camera_client::StoreError& e) {
            failure = e.what();
            break;
        }
        latencies.push_back(latencyMs);
        const auto& p = frame->header.pose;
        json entry{
            {"path", path},
            {"sequence", frame->header.sequence},
            {"capture_time_us", frame->header.captureTimeUs},
            {"width", frame->header.width},
            {"height", frame->header.height},
            {"bytes", frame->jpeg.size()},
            {"latency_ms", std::round(latencyMs * 10) / 10},
            {"pose", p.valid ? json{{"x_mm", p.xMm}, {"y_mm", p.yMm}, {"heading_deg", p.headingDeg}}
                             : json(nullptr)}};
        if (!asJson)
            std::cout << path << "  #" << frame->header.sequence << "  " << frame->header.width
                      << "x" << frame->header.height << "  latency " << entry["latency_ms"].dump()
                      << " ms\n";
        stored.push_back(entry);
        deadline = std::chrono::steady_clock::now() + fromSeconds(o.timeout_s);
    }
    const std::uint64_t dropped = camera.stats().dropped;
    if (!o.keepStreaming) {
        try {
            camera.stop();
        } catch (const camera_client::CameraLinkError&) {
            // The hub or rosad is gone: its camera stops with it, nothing to undo.
        }
    }
    client.close();
    std::sort(latencies.begin(), latencies.end());
    const double median = latencies.empty() ? 0 : latencies[latencies.size() / 2];
    if (interrupted && failure.empty())
        failure = "interrupted";
    if (asJson) {
        printJson({{"stored", stored},
                   {"count", stored.size()},
                   {"dropped", dropped},
                   {"leftovers_removed", store->leftoversRemoved()},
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
