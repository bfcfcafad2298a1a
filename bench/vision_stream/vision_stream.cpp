// bench_vision_stream: rosad's camera module (the simulated camera) -> the hub -> a viewer
// that decodes every frame as ROSA Vision does, while a Ground Station client sends
// mobility commands (GetConfig, answered by rosad's mobility module) through the same hub
// and times each answer. Three phases in one run:
//   baseline  no images: the command round trip alone;
//   stream    640x480 at 15 fps: frame rate, latency (capture to decoded), dropped frames,
//             and the command round trip again;
//   cpu       640x480 at 5 fps: the camera module's capture thread CPU (render + JPEG +
//             publish), and what of it is the simulator's rendering.
// Prints its figures; docs/camera-protocol.md quotes them. Not a test: the machine may be
// shared, and the figures say so when they are off.
#include <opencv2/imgcodecs.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <thread>
#include <vector>

#include "rosa/camera_protocol/protocol.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad_camera/camera_module.h"
#include "rosa/rosad_mobility/mobility_module.h"
#include "rosa/scene/rover_camera.h"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace cam = rosa::camera_protocol;
namespace hub = rosa::hub;

const std::string kSecret = "bench-vision-secret-0123456789";

double threadCpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
}

std::unique_ptr<hub::Client> connect(std::uint16_t port, const std::string& name) {
    hub::ClientOptions o;
    o.hub = {"127.0.0.1", port};
    o.secret = kSecret;
    o.moduleName = name;
    auto c = std::make_unique<hub::Client>(o);
    c->connect();
    return c;
}

// The Ground Station: one mobility command every 50 ms, each timed to its answer.
std::vector<double> commandRoundTrips(hub::Client& ground, double seconds) {
    std::vector<double> ms;
    std::uint64_t id = 1;
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) {
        const auto sent = Clock::now();
        const std::uint64_t commandId = id++;
        ground.send("rosad", rosa::msg::MobilityCommand, 6 /* GetConfig */,
                    hub::Message::bytes(json{{"command_id", commandId}}.dump()));
        while (auto reply = ground.receive({rosa::msg::MobilityReply, std::nullopt, "rosad"}, 1s)) {
            const json j = json::parse(reply->payloadText());
            if (j.value("command_id", std::uint64_t{0}) == commandId) {
                ms.push_back(
                    std::chrono::duration<double, std::milli>(Clock::now() - sent).count());
                break;
            }
        }
        std::this_thread::sleep_until(sent + 50ms);
    }
    return ms;
}

struct Viewer {
    std::mutex mutex;
    std::vector<double> latencyMs;
    std::uint64_t frames = 0, dropped = 0;
    std::optional<std::uint64_t> last;
    Clock::time_point first, latest;
    std::optional<cam::CameraStatus> status;
};

void view(hub::Client& client, Viewer& v, const std::atomic<bool>& quit) {
    while (!quit) {
        auto m = client.receive({rosa::msg::CameraImage, std::nullopt, "rosad"}, 100ms);
        if (!m)
            continue;
        if (m->minor == cam::Status) {
            std::lock_guard<std::mutex> lock(v.mutex);
            v.status = cam::statusFromJson(json::parse(m->payloadText()));
            continue;
        }
        const cam::CameraFrame f = cam::decodeFrame(m->payload);
        const cv::Mat image = cv::imdecode(f.jpeg, cv::IMREAD_COLOR);  // as the window does
        const auto nowUs = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
        std::lock_guard<std::mutex> lock(v.mutex);
        if (image.empty())
            continue;
        v.latencyMs.push_back(static_cast<double>(nowUs - f.header.captureTimeUs) / 1000);
        if (v.last && f.header.sequence > *v.last + 1)
            v.dropped += f.header.sequence - *v.last - 1;
        v.last = f.header.sequence;
        if (v.frames++ == 0)
            v.first = Clock::now();
        v.latest = Clock::now();
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "bench_vision_stream: the rover camera through the hub, with the Ground "
        "Station's commands alongside"};
    double seconds = 10;
    app.add_option("--seconds", seconds, "Length of each phase")->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    hub::ServerOptions options;
    options.listen = {"127.0.0.1", 0};
    options.secret = kSecret;
    hub::Server server(options);
    server.start();
    rosa::rosad::DaemonConfig config;
    config.hub = {"127.0.0.1", server.port()};
    config.simulate = true;
    config.logLevel = "warn";
    config.modules = {{"camera", {{"status_period_ms", 500}}}};
    rosa::rosad::Daemon daemon(config, kSecret);
    daemon.addModule(rosa::rosad_mobility::makeMobilityModule());
    daemon.addModule(rosa::rosad_camera::makeCameraModule({config.hub, kSecret, "rosad", {}}));
    std::thread loop([&] { daemon.run(); });
    while (!daemon.running())
        std::this_thread::sleep_for(10ms);

    auto ground = connect(server.port(), "ground-station");
    ground->subscribe({rosa::msg::MobilityReply, std::nullopt, "rosad"});
    auto viewerClient = connect(server.port(), "rosa-vision");
    viewerClient->subscribe({rosa::msg::CameraImage, std::nullopt, "rosad"});

    std::printf("phase baseline: no images, %.0f s of Ground Station commands\n", seconds);
    const auto baseline = commandRoundTrips(*ground, seconds);
    std::printf("  commands: %zu, round trip p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
                baseline.size(), percentile(baseline, 0.5), percentile(baseline, 0.99),
                percentile(baseline, 1.0));

    Viewer viewer;
    std::atomic<bool> quit{false};
    std::thread viewing([&] { view(*viewerClient, viewer, quit); });
    auto startStream = [&](double rate) {
        viewerClient->send(
            "rosad", rosa::msg::CameraCommand, cam::Start,
            hub::Message::bytes(json{{"rate_hz", rate}, {"width", 640}, {"height", 480}}.dump()));
    };
    std::printf("phase stream: 640x480 at 15 fps, %.0f s, commands alongside\n", seconds);
    startStream(15);
    std::this_thread::sleep_for(1s);  // the camera turns on
    {
        std::lock_guard<std::mutex> lock(viewer.mutex);
        viewer.latencyMs.clear();
        viewer.frames = viewer.dropped = 0;
    }
    const auto streaming = commandRoundTrips(*ground, seconds);
    {
        std::lock_guard<std::mutex> lock(viewer.mutex);
        const double span = std::chrono::duration<double>(viewer.latest - viewer.first).count();
        std::printf("  frames: %llu in %.1f s = %.1f fps (asked 15), dropped %llu\n",
                    static_cast<unsigned long long>(viewer.frames), span,
                    span > 0 ? static_cast<double>(viewer.frames - 1) / span : 0.0,
                    static_cast<unsigned long long>(viewer.dropped));
        std::printf("  latency capture -> decoded: p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
                    percentile(viewer.latencyMs, 0.5), percentile(viewer.latencyMs, 0.99),
                    percentile(viewer.latencyMs, 1.0));
    }
    std::printf(
        "  commands: %zu, round trip p50 %.2f ms, p99 %.2f ms, max %.2f ms (target p99 < 5 ms)\n",
        streaming.size(), percentile(streaming, 0.5), percentile(streaming, 0.99),
        percentile(streaming, 1.0));

    std::printf("phase cpu: 640x480 at 5 fps, %.0f s\n", seconds);
    startStream(5);
    std::this_thread::sleep_for(1500ms);
    auto cpuNow = [&] {
        std::lock_guard<std::mutex> lock(viewer.mutex);
        return viewer.status ? viewer.status->cpuSeconds : 0.0;
    };
    const double cpu0 = cpuNow();
    const auto t0 = Clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    std::this_thread::sleep_for(600ms);  // one more status period
    const double cpu1 = cpuNow();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count() - 0.6;
    // What the simulator's rendering costs of that (a real camera's module has no renderer).
    // CPU time, not wall time: on a busy machine the two differ.
    rosa::scene::RoverCameraRenderer renderer;
    const double r0 = threadCpuSeconds();
    for (int i = 0; i < 30; ++i)
        renderer.render({-2000.0 + i, 0, 0}, static_cast<std::uint64_t>(i));
    const double renderMs = (threadCpuSeconds() - r0) * 1000 / 30;
    const double percent = 100 * (cpu1 - cpu0) / wall;
    std::printf("  camera module capture thread: %.1f %% of one core (target < 15 %%)\n", percent);
    std::printf(
        "  of which the simulated camera's rendering: %.1f ms a frame = %.1f %% at 5 fps; "
        "JPEG + publish: %.1f %%\n",
        renderMs, renderMs * 5 / 10, percent - renderMs * 5 / 10);
    std::printf("  rendering alone at 15 fps would be %.1f %% of one core\n", renderMs * 15 / 10);

    viewerClient->send("rosad", rosa::msg::CameraCommand, cam::Stop, {});
    quit = true;
    viewing.join();
    ground->close();
    viewerClient->close();
    daemon.requestStop();
    loop.join();
    return 0;
}
