// bench_hub: the hub against a ZeroMQ XPUB/XSUB proxy (libzmq), in one run on loopback.
// Each broker runs in its own child process (so its memory can be read alone): the hub
// is the deployed rosa-hub program; the clients run here. Figures: round-trip latency of small
// messages (p50/p99), messages per second, 640x480 JPEG frames per second to four subscribers while
// a fifth is stalled, command latency during that image stream, and broker memory with 20 clients.
//
//   bench_hub [--seconds S] [--rtt-samples N] [--throughput-messages N] [--fps F]
//             [--hub-program PATH]
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zmq.h>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rosa/hub/client.h"
#include "rosa/hub/raw_peer.h"
#include "rosa/hub/server.h"

namespace {

using Clock = std::chrono::steady_clock;
using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;
const std::string kSecret = "benchmark-secret-0123456789";
constexpr int kWindow = 200;  // messages in flight in the throughput test

struct Settings {
    double seconds = 3.0;
    int rttSamples = 2000;
    int throughputMessages = 100000;
    double fps = 100.0;
};

struct Figures {
    double rttP50us = 0, rttP99us = 0;
    double throughput = 0, lossPercent = 0;
    double fpsMin = 0, fpsMean = 0, offeredFps = 0;
    double cmdP50ms = 0, cmdP99ms = 0, cmdMaxMs = 0;
    std::uint64_t stalledDrops = 0;
    bool stalledDropsKnown = false;
    double rss20MiB = 0, peakMiB = 0, anon20MiB = 0, idleMiB = 0;
    std::size_t cmdCount = 0;
};

double percentile(std::vector<double> v, double p) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    const std::size_t i =
        std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
    return v[i];
}

std::int64_t nowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
        .count();
}

Bytes stamped(std::size_t size) {
    Bytes b(std::max<std::size_t>(size, 8), 0);
    const std::int64_t t = nowNs();
    std::memcpy(b.data(), &t, sizeof t);
    return b;
}

std::int64_t stampOf(const std::uint8_t* data) {
    std::int64_t t = 0;
    std::memcpy(&t, data, sizeof t);
    return t;
}

double rssMiB(pid_t pid, const char* field) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind(field, 0) == 0) {
            std::istringstream s(line.substr(std::strlen(field)));
            double kib = 0;
            s >> kib;
            return kib / 1024.0;
        }
    }
    return 0;
}

Bytes makeJpeg() {
    cv::Mat image(480, 640, CV_8UC3);
    cv::RNG rng(42);
    for (int y = 0; y < image.rows; ++y) {
        for (int x = 0; x < image.cols; ++x) {
            image.at<cv::Vec3b>(y, x) =
                cv::Vec3b(static_cast<uchar>(x * 255 / 640), static_cast<uchar>(y * 255 / 480),
                          static_cast<uchar>((x + y) % 256));
        }
    }
    cv::Mat noise(image.size(), image.type());
    rng.fill(noise, cv::RNG::NORMAL, 0, 20);
    image += noise;
    for (int i = 0; i < 30; ++i) {
        cv::circle(image, {rng.uniform(0, 640), rng.uniform(0, 480)}, rng.uniform(5, 60),
                   cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), -1);
    }
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    return Bytes(jpeg.begin(), jpeg.end());
}

// Waits until fewer than kWindow messages are in flight; false if none arrives for 3 s
// (the broker dropped one, so the window would never open again).
bool windowOpens(int sent, const std::atomic<int>& received) {
    auto deadline = Clock::now() + 3s;
    int seen = received;
    while (sent - received >= kWindow) {
        if (received != seen) {
            seen = received;
            deadline = Clock::now() + 3s;
        } else if (Clock::now() > deadline) {
            return false;
        }
        std::this_thread::yield();
    }
    return true;
}

// ---- broker child processes ----

struct Child {
    pid_t pid = -1;
    std::vector<int> ports;
    void stop() {
        if (pid > 0) {
            kill(pid, SIGTERM);
            int status = 0;
            waitpid(pid, &status, 0);
            pid = -1;
        }
    }
};

// The hub as deployed: the rosa-hub program, so its memory is the program's own.
Child startHub(const std::string& program, const std::string& secretFile) {
    int fds[2];
    if (pipe(fds) != 0)
        throw std::runtime_error("pipe failed");
    const pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 1);
        ::close(fds[0]);
        ::close(fds[1]);
        execl(program.c_str(), program.c_str(), "--listen", "127.0.0.1:0", "--secret-file",
              secretFile.c_str(), "--log-level", "warn", nullptr);
        _exit(127);
    }
    ::close(fds[1]);
    // "rosa-hub: listening on 127.0.0.1:PORT"
    std::string line;
    char c = 0;
    while (::read(fds[0], &c, 1) == 1 && c != '\n')
        line += c;
    ::close(fds[0]);
    const auto colon = line.rfind(':');
    if (colon == std::string::npos)
        throw std::runtime_error(program + " did not start");
    return Child{pid, {std::stoi(line.substr(colon + 1))}};
}

// A secret file for the hub (mode 600, as it demands).
std::string writeSecretFile() {
    char path[] = "/tmp/bench_hub_secret_XXXXXX";
    const int fd = mkstemp(path);
    if (fd < 0 ||
        ::write(fd, kSecret.data(), kSecret.size()) != static_cast<ssize_t>(kSecret.size()))
        throw std::runtime_error("cannot write a secret file in /tmp");
    ::close(fd);
    return path;
}

int endpointPort(void* socket) {
    char endpoint[256] = {};
    size_t size = sizeof endpoint;
    zmq_getsockopt(socket, ZMQ_LAST_ENDPOINT, endpoint, &size);
    const std::string text = endpoint;
    return std::stoi(text.substr(text.rfind(':') + 1));
}

Child forkZmqProxy() {
    int fds[2];
    if (pipe(fds) != 0)
        throw std::runtime_error("pipe failed");
    const pid_t pid = fork();
    if (pid == 0) {
        ::close(fds[0]);
        void* context = zmq_ctx_new();
        void* xsub = zmq_socket(context, ZMQ_XSUB);
        void* xpub = zmq_socket(context, ZMQ_XPUB);
        zmq_bind(xsub, "tcp://127.0.0.1:*");
        zmq_bind(xpub, "tcp://127.0.0.1:*");
        const int ports[2] = {endpointPort(xsub), endpointPort(xpub)};
        (void)!::write(fds[1], ports, sizeof ports);
        zmq_proxy(xsub, xpub, nullptr);  // runs until the process is killed
        _exit(0);
    }
    ::close(fds[1]);
    int ports[2] = {};
    if (::read(fds[0], ports, sizeof ports) != sizeof ports) {
        throw std::runtime_error("zmq proxy child died");
    }
    ::close(fds[0]);
    return Child{pid, {ports[0], ports[1]}};
}

// ---- the hub's side ----

std::unique_ptr<rosa::hub::Client> hubClient(int port, const std::string& name) {
    rosa::hub::ClientOptions o;
    o.hub = {"127.0.0.1", static_cast<std::uint16_t>(port)};
    o.secret = kSecret;
    o.moduleName = name;
    o.inboxCapacity = 1 << 16;
    auto c = std::make_unique<rosa::hub::Client>(o);
    c->connect();
    return c;
}

Figures benchHub(const Settings& settings, const Bytes& jpeg, pid_t hubPid, int port) {
    using namespace rosa::hub;
    Figures f;
    f.idleMiB = rssMiB(hubPid, "VmRSS:");
    // Memory with 20 clients, first, while the hub is fresh.
    {
        std::vector<std::unique_ptr<Client>> clients;
        for (int i = 0; i < 20; ++i) {
            clients.push_back(hubClient(port, "idle-" + std::to_string(i)));
            clients.back()->subscribe({101, std::nullopt, ""});
        }
        clients.front()->ping("idle-19");
        f.rss20MiB = rssMiB(hubPid, "VmRSS:");
        f.anon20MiB = rssMiB(hubPid, "RssAnon:");
    }
    // Round trip: A publishes to B, B publishes the same bytes back.
    {
        auto a = hubClient(port, "rtt-a");
        auto b = hubClient(port, "rtt-b");
        a->subscribe({11, std::nullopt, ""});
        b->subscribe({10, std::nullopt, ""});
        std::atomic<bool> done{false};
        std::thread echo([&] {
            while (!done) {
                if (auto m = b->receive({}, 50ms)) {
                    b->publish(11, 0, std::move(m->payload), Delivery::Reliable);
                }
            }
        });
        std::vector<double> rtts;
        for (int i = 0; i < settings.rttSamples + 200; ++i) {
            const auto start = Clock::now();
            a->publish(10, 0, Bytes(32, 1), Delivery::Reliable);
            if (!a->receive({}, 1s))
                continue;
            if (i >= 200)
                rtts.push_back(
                    std::chrono::duration<double, std::micro>(Clock::now() - start).count());
        }
        done = true;
        echo.join();
        f.rttP50us = percentile(rtts, 0.5);
        f.rttP99us = percentile(rtts, 0.99);
    }
    // Throughput: one publisher, one subscriber, 64-byte messages as fast as the pair takes
    // them without loss: at most kWindow messages in flight (both brokers drop beyond
    // their queue bounds, so an unpaced publisher measures drops, not throughput).
    {
        auto pub = hubClient(port, "tp-pub");
        auto sub = hubClient(port, "tp-sub");
        sub->subscribe({12, std::nullopt, ""});
        std::atomic<int> received{0};
        std::atomic<bool> done{false};
        std::thread reader([&] {
            while (!done) {
                if (sub->receive({}, 20ms))
                    ++received;
            }
        });
        const auto start = Clock::now();
        int sent = 0;
        while (sent < settings.throughputMessages) {
            if (!windowOpens(sent, received))
                break;  // a message was lost: the rest would wait for ever
            if (pub->publish(12, 0, Bytes(64, 2), Delivery::Reliable))
                ++sent;
        }
        const auto deadline = Clock::now() + 3s;
        while (received < sent && Clock::now() < deadline)
            std::this_thread::yield();
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        done = true;
        reader.join();
        f.throughput = received / elapsed;
        f.lossPercent = 100.0 * (sent - received) / sent;
    }
    // Images to four subscribers while a fifth is stalled, and commands meanwhile.
    {
        RawPeer stalled({"127.0.0.1", static_cast<std::uint16_t>(port)}, 4096);
        stalled.authenticate(kSecret);
        stalled.registerAs("stalled-viewer");
        stalled.subscribe({301, std::nullopt, ""});
        auto camera = hubClient(port, "camera");
        auto ground = hubClient(port, "ground");
        auto rover = hubClient(port, "rover");
        std::vector<std::unique_ptr<Client>> viewers;
        for (int i = 0; i < 4; ++i) {
            viewers.push_back(hubClient(port, "viewer-" + std::to_string(i)));
            viewers.back()->subscribe({301, std::nullopt, ""});
        }
        std::atomic<bool> done{false};
        std::vector<int> frames(4, 0);
        std::vector<std::thread> threads;
        for (int i = 0; i < 4; ++i) {
            threads.emplace_back([&, i] {
                while (!done) {
                    if (viewers[i]->receive({}, 20ms))
                        ++frames[i];
                }
            });
        }
        std::vector<double> latencies;
        threads.emplace_back([&] {
            while (!done) {
                if (auto m = rover->receive({}, 20ms)) {
                    latencies.push_back((nowNs() - stampOf(m->payload.data())) / 1e6);
                }
            }
        });
        std::thread commander([&] {
            while (!done) {
                ground->send("rover", 200, 1, stamped(32), Delivery::Reliable);
                std::this_thread::sleep_for(10ms);
            }
        });
        const auto start = Clock::now();
        const auto period = std::chrono::duration<double>(1.0 / settings.fps);
        int offered = 0;
        while (Clock::now() - start < std::chrono::duration<double>(settings.seconds)) {
            camera->publish(301, 0, jpeg, Delivery::LatestOnly);
            ++offered;
            std::this_thread::sleep_until(
                start + std::chrono::duration_cast<Clock::duration>(period * offered));
        }
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        std::this_thread::sleep_for(100ms);
        done = true;
        commander.join();
        for (auto& t : threads)
            t.join();
        f.offeredFps = offered / elapsed;
        double sum = 0, minimum = 1e9;
        for (int n : frames) {
            sum += n / elapsed;
            minimum = std::min(minimum, n / elapsed);
        }
        f.fpsMean = sum / 4;
        f.fpsMin = minimum;
        f.cmdP50ms = percentile(latencies, 0.5);
        f.cmdP99ms = percentile(latencies, 0.99);
        f.cmdMaxMs = latencies.empty() ? 0 : *std::max_element(latencies.begin(), latencies.end());
        f.cmdCount = latencies.size();
        const auto stats = ground->hubStats();
        for (const auto& m : stats["per_module"]) {
            if (m["name"] == "stalled-viewer") {
                f.stalledDrops = m["dropped_latest_only"].get<std::uint64_t>();
                f.stalledDropsKnown = true;
            }
        }
    }
    f.peakMiB = rssMiB(hubPid, "VmHWM:");
    return f;
}

// ---- the ZeroMQ side ----

struct ZmqSocket {
    void* socket = nullptr;
    ZmqSocket(void* context, int type, const std::string& endpoint) {
        socket = zmq_socket(context, type);
        int linger = 0;
        zmq_setsockopt(socket, ZMQ_LINGER, &linger, sizeof linger);
        zmq_connect(socket, endpoint.c_str());
    }
    ~ZmqSocket() { zmq_close(socket); }
    void subscribe(char topic) { zmq_setsockopt(socket, ZMQ_SUBSCRIBE, &topic, 1); }
    void send(char topic, const Bytes& payload, int flags = 0) {
        zmq_msg_t m;
        zmq_msg_init_size(&m, payload.size() + 1);
        auto* data = static_cast<std::uint8_t*>(zmq_msg_data(&m));
        data[0] = static_cast<std::uint8_t>(topic);
        std::memcpy(data + 1, payload.data(), payload.size());
        zmq_msg_send(&m, socket, flags);
    }
    // Waits up to timeoutMs; returns the payload without the topic byte.
    std::optional<Bytes> receive(int timeoutMs) {
        zmq_pollitem_t item{socket, 0, ZMQ_POLLIN, 0};
        if (zmq_poll(&item, 1, timeoutMs) <= 0)
            return std::nullopt;
        zmq_msg_t m;
        zmq_msg_init(&m);
        if (zmq_msg_recv(&m, socket, ZMQ_DONTWAIT) < 0) {
            zmq_msg_close(&m);
            return std::nullopt;
        }
        const auto* data = static_cast<const std::uint8_t*>(zmq_msg_data(&m));
        Bytes payload(data + 1, data + zmq_msg_size(&m));
        zmq_msg_close(&m);
        return payload;
    }
};

// Publishes probes until the subscriber sees one (ZeroMQ subscriptions propagate late).
void joinZmq(ZmqSocket& pub, ZmqSocket& sub, char topic) {
    for (int i = 0; i < 500; ++i) {
        pub.send(topic, Bytes(8, 0xEE));
        if (sub.receive(10))
            break;
    }
    while (sub.receive(50)) {
    }
}

Figures benchZmq(const Settings& settings, const Bytes& jpeg, const Child& proxy) {
    Figures f;
    const std::string in = "tcp://127.0.0.1:" + std::to_string(proxy.ports[0]);
    const std::string out = "tcp://127.0.0.1:" + std::to_string(proxy.ports[1]);
    f.idleMiB = rssMiB(proxy.pid, "VmRSS:");
    void* context = zmq_ctx_new();
    {
        std::vector<std::unique_ptr<ZmqSocket>> clients;
        for (int i = 0; i < 10; ++i) {
            clients.push_back(std::make_unique<ZmqSocket>(context, ZMQ_PUB, in));
            clients.push_back(std::make_unique<ZmqSocket>(context, ZMQ_SUB, out));
            clients.back()->subscribe('M');
        }
        std::this_thread::sleep_for(300ms);  // let the 20 connections settle
        f.rss20MiB = rssMiB(proxy.pid, "VmRSS:");
        f.anon20MiB = rssMiB(proxy.pid, "RssAnon:");
    }
    {
        ZmqSocket aPub(context, ZMQ_PUB, in), aSub(context, ZMQ_SUB, out);
        ZmqSocket bPub(context, ZMQ_PUB, in), bSub(context, ZMQ_SUB, out);
        aSub.subscribe('B');
        bSub.subscribe('A');
        joinZmq(aPub, bSub, 'A');
        joinZmq(bPub, aSub, 'B');
        std::atomic<bool> done{false};
        std::thread echo([&] {
            while (!done) {
                if (auto m = bSub.receive(50))
                    bPub.send('B', *m);
            }
        });
        std::vector<double> rtts;
        for (int i = 0; i < settings.rttSamples + 200; ++i) {
            const auto start = Clock::now();
            aPub.send('A', Bytes(32, 1));
            if (!aSub.receive(1000))
                continue;
            if (i >= 200)
                rtts.push_back(
                    std::chrono::duration<double, std::micro>(Clock::now() - start).count());
        }
        done = true;
        echo.join();
        f.rttP50us = percentile(rtts, 0.5);
        f.rttP99us = percentile(rtts, 0.99);
    }
    {
        ZmqSocket pub(context, ZMQ_PUB, in), sub(context, ZMQ_SUB, out);
        sub.subscribe('T');
        joinZmq(pub, sub, 'T');
        std::atomic<int> received{0};
        std::atomic<bool> done{false};
        std::thread reader([&] {
            while (!done) {
                if (sub.receive(20))
                    ++received;
            }
        });
        const auto start = Clock::now();
        int sent = 0;
        while (sent < settings.throughputMessages) {
            if (!windowOpens(sent, received))
                break;  // a message was lost: the rest would wait for ever
            pub.send('T', Bytes(64, 2));
            ++sent;
        }
        const auto deadline = Clock::now() + 3s;
        while (received < sent && Clock::now() < deadline)
            std::this_thread::yield();
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        done = true;
        reader.join();
        f.throughput = received / elapsed;
        f.lossPercent = 100.0 * (sent - received) / sent;
    }
    {
        ZmqSocket camera(context, ZMQ_PUB, in), ground(context, ZMQ_PUB, in);
        ZmqSocket rover(context, ZMQ_SUB, out);
        rover.subscribe('C');
        joinZmq(ground, rover, 'C');
        // The stalled viewer: subscribed, small buffers, never reads.
        void* stalled = zmq_socket(context, ZMQ_SUB);
        int small = 4096, hwm = 2, linger = 0;
        zmq_setsockopt(stalled, ZMQ_RCVBUF, &small, sizeof small);
        zmq_setsockopt(stalled, ZMQ_RCVHWM, &hwm, sizeof hwm);
        zmq_setsockopt(stalled, ZMQ_LINGER, &linger, sizeof linger);
        zmq_connect(stalled, out.c_str());
        const char image = 'I';
        zmq_setsockopt(stalled, ZMQ_SUBSCRIBE, &image, 1);
        std::vector<std::unique_ptr<ZmqSocket>> viewers;
        for (int i = 0; i < 4; ++i) {
            viewers.push_back(std::make_unique<ZmqSocket>(context, ZMQ_SUB, out));
            viewers.back()->subscribe('I');
            joinZmq(camera, *viewers.back(), 'I');
        }
        std::atomic<bool> done{false};
        std::vector<int> frames(4, 0);
        std::vector<std::thread> threads;
        for (int i = 0; i < 4; ++i) {
            threads.emplace_back([&, i] {
                while (!done) {
                    if (viewers[i]->receive(20))
                        ++frames[i];
                }
            });
        }
        std::vector<double> latencies;
        threads.emplace_back([&] {
            while (!done) {
                if (auto m = rover.receive(20))
                    latencies.push_back((nowNs() - stampOf(m->data())) / 1e6);
            }
        });
        std::thread commander([&] {
            while (!done) {
                ground.send('C', stamped(32));
                std::this_thread::sleep_for(10ms);
            }
        });
        const auto start = Clock::now();
        const auto period = std::chrono::duration<double>(1.0 / settings.fps);
        int offered = 0;
        while (Clock::now() - start < std::chrono::duration<double>(settings.seconds)) {
            camera.send('I', jpeg, ZMQ_DONTWAIT);
            ++offered;
            std::this_thread::sleep_until(
                start + std::chrono::duration_cast<Clock::duration>(period * offered));
        }
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        std::this_thread::sleep_for(100ms);
        done = true;
        commander.join();
        for (auto& t : threads)
            t.join();
        f.offeredFps = offered / elapsed;
        double sum = 0, minimum = 1e9;
        for (int n : frames) {
            sum += n / elapsed;
            minimum = std::min(minimum, n / elapsed);
        }
        f.fpsMean = sum / 4;
        f.fpsMin = minimum;
        f.cmdP50ms = percentile(latencies, 0.5);
        f.cmdP99ms = percentile(latencies, 0.99);
        f.cmdMaxMs = latencies.empty() ? 0 : *std::max_element(latencies.begin(), latencies.end());
        f.cmdCount = latencies.size();
        zmq_close(stalled);
    }
    f.peakMiB = rssMiB(proxy.pid, "VmHWM:");
    zmq_ctx_term(context);
    return f;
}

std::string fixed(double v, int precision) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(precision) << v;
    return s.str();
}

}  // namespace

int main(int argc, char** argv) {
    Settings settings;
    CLI::App app{"bench_hub: the rosa hub against a ZeroMQ XPUB/XSUB proxy on loopback"};
    app.add_option("--seconds", settings.seconds, "Length of the image stream")
        ->capture_default_str();
    app.add_option("--rtt-samples", settings.rttSamples, "Round trips measured")
        ->capture_default_str();
    app.add_option("--throughput-messages", settings.throughputMessages,
                   "Messages published in the throughput test")
        ->capture_default_str();
    app.add_option("--fps", settings.fps, "Frames per second the camera offers")
        ->capture_default_str();
    std::string hubProgram = ROSA_HUB_PROGRAM;
    app.add_option("--hub-program", hubProgram, "The hub program to measure")
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    spdlog::set_level(spdlog::level::warn);

    // Brokers first, before this process starts any thread.
    const std::string secretFile = writeSecretFile();
    Child hub = startHub(hubProgram, secretFile);
    ::unlink(secretFile.c_str());  // read at start-up
    Child proxy = forkZmqProxy();
    const Bytes jpeg = makeJpeg();
    std::cout << "bench_hub: loopback, " << std::thread::hardware_concurrency() << " cores; JPEG "
              << jpeg.size() / 1024 << " KiB (640x480), offered at " << settings.fps
              << " frames/s for " << settings.seconds << " s; " << settings.rttSamples
              << " round trips; " << settings.throughputMessages << " x 64 B messages\n"
              << std::flush;
    Figures h, z;
    try {
        h = benchHub(settings, jpeg, hub.pid, hub.ports[0]);
        z = benchZmq(settings, jpeg, proxy);
    } catch (const std::exception& e) {
        std::cerr << "bench_hub: " << e.what() << "\n";
        hub.stop();
        proxy.stop();
        return 1;
    }
    hub.stop();
    proxy.stop();

    struct Row {
        std::string name, hub, zmq, target;
    };
    const auto pass = [](bool ok) { return ok ? "ok" : "MISSED"; };
    const std::vector<Row> rows = {
        {"round trip, 32 B, p50 (us)", fixed(h.rttP50us, 0), fixed(z.rttP50us, 0),
         std::string("<= ZeroMQ: ") + pass(h.rttP50us <= z.rttP50us)},
        {"round trip, 32 B, p99 (us)", fixed(h.rttP99us, 0), fixed(z.rttP99us, 0),
         std::string("<= ZeroMQ: ") + pass(h.rttP99us <= z.rttP99us)},
        {"throughput, 64 B, 200 in flight (msgs/s)", fixed(h.throughput, 0), fixed(z.throughput, 0),
         std::string(">= ZeroMQ: ") + pass(h.throughput >= z.throughput)},
        {"  messages lost (%)", fixed(h.lossPercent, 1), fixed(z.lossPercent, 1), ""},
        {"JPEG frames/s per healthy viewer, min", fixed(h.fpsMin, 1), fixed(z.fpsMin, 1),
         std::string(">= 30: ") + pass(h.fpsMin >= 30)},
        {"JPEG frames/s per healthy viewer, mean", fixed(h.fpsMean, 1), fixed(z.fpsMean, 1), ""},
        {"  frames/s offered by the camera", fixed(h.offeredFps, 1), fixed(z.offeredFps, 1), ""},
        {"command latency during images, p50 (ms)", fixed(h.cmdP50ms, 2), fixed(z.cmdP50ms, 2), ""},
        {"command latency during images, p99 (ms)", fixed(h.cmdP99ms, 2), fixed(z.cmdP99ms, 2),
         std::string("< 5 ms: ") + pass(h.cmdP99ms < 5)},
        {"command latency during images, max (ms)", fixed(h.cmdMaxMs, 2), fixed(z.cmdMaxMs, 2), ""},
        {"  commands measured", std::to_string(h.cmdCount), std::to_string(z.cmdCount), ""},
        {"stalled viewer's frames dropped (counted)",
         h.stalledDropsKnown ? std::to_string(h.stalledDrops) : "?", "not counted", ""},
        {"broker RSS before any client (MiB)", fixed(h.idleMiB, 1), fixed(z.idleMiB, 1), ""},
        {"broker RSS with 20 clients (MiB)", fixed(h.rss20MiB, 1), fixed(z.rss20MiB, 1),
         std::string("< 20 MiB: ") + pass(h.rss20MiB < 20)},
        {"  of which private heap (RssAnon, MiB)", fixed(h.anon20MiB, 1), fixed(z.anon20MiB, 1),
         ""},
        {"broker peak RSS over the run (MiB)", fixed(h.peakMiB, 1), fixed(z.peakMiB, 1), ""},
    };
    std::cout << "\n| figure | rosa hub | ZeroMQ XPUB/XSUB | target |\n|---|---:|---:|---|\n";
    for (const Row& r : rows) {
        std::cout << "| " << r.name << " | " << r.hub << " | " << r.zmq << " | " << r.target
                  << " |\n";
    }
    return 0;
}
