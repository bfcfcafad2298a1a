// bench_hub: the hub against a ZeroMQ XPUB/XSUB proxy (libzmq) and a NATS server (nats-server,
// driven by a raw-protocol client of our own), in one run on loopback.
// Each broker runs in its own child process (so its memory can be read alone): the hub
// is the deployed rosa-hub program, NATS the nats-server program (skipped, saying so, where it is
// not installed); the clients run here. Figures: round-trip latency of small
// messages (p50/p99), messages per second, 640x480 JPEG frames per second to four subscribers while
// a fifth is stalled, command latency during that image stream, and broker memory with 20 clients.
//
//   bench_hub [--seconds S] [--rtt-samples N] [--throughput-messages N] [--fps F]
//             [--hub-program PATH] [--nats-server PATH]
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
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
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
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
    int delivered = 0, sent = 0;  // throughput test: messages received / published
    bool imagesMeasured = true;   // the JPEG and command rows (not run against NATS)
    // ZeroMQ only: the throughput test at libzmq's default high-water marks (the earlier row).
    double defaultHwmThroughput = 0, defaultHwmLossPercent = 0;
    int defaultHwmDelivered = 0, defaultHwmSent = 0;
};

// The machine is shared: every run says how busy it was.
std::string loadAverage() {
    std::ifstream in("/proc/loadavg");
    double one = 0, five = 0, fifteen = 0;
    if (!(in >> one >> five >> fifteen))
        return "unknown";
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << one << " / " << five << " / " << fifteen;
    return s.str();
}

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
        prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlives the benchmark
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

// unlimitedHwm: high-water marks of 0 on both proxy sockets, so the proxy can never drop
// (the loss-free configuration of the throughput row); otherwise libzmq's defaults (1000).
Child forkZmqProxy(bool unlimitedHwm) {
    int fds[2];
    if (pipe(fds) != 0)
        throw std::runtime_error("pipe failed");
    const pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        ::close(fds[0]);
        void* context = zmq_ctx_new();
        void* xsub = zmq_socket(context, ZMQ_XSUB);
        void* xpub = zmq_socket(context, ZMQ_XPUB);
        if (unlimitedHwm) {
            const int zero = 0;
            for (void* socket : {xsub, xpub}) {
                zmq_setsockopt(socket, ZMQ_SNDHWM, &zero, sizeof zero);
                zmq_setsockopt(socket, ZMQ_RCVHWM, &zero, sizeof zero);
            }
        }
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

// ---- NATS: nats-server as a child, and a raw-protocol client of our own ----

// The nats-server program: the one given, else the first on PATH or in the sbin folders
// (Debian installs it as /usr/sbin/nats-server). Empty if there is none.
std::string findNatsServer(const std::string& given) {
    if (!given.empty())
        return ::access(given.c_str(), X_OK) == 0 ? given : "";
    std::vector<std::string> dirs;
    if (const char* path = std::getenv("PATH")) {
        std::istringstream s(path);
        std::string dir;
        while (std::getline(s, dir, ':'))
            if (!dir.empty())
                dirs.push_back(dir);
    }
    for (const char* dir : {"/usr/sbin", "/usr/local/sbin", "/sbin", "/usr/bin"})
        dirs.emplace_back(dir);
    for (const auto& dir : dirs) {
        const std::string candidate = dir + "/nats-server";
        if (::access(candidate.c_str(), X_OK) == 0)
            return candidate;
    }
    return "";
}

// A port the kernel just handed out on 127.0.0.1 (nats-server needs a number, not 0).
int freeLoopbackPort() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t size = sizeof address;
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size) != 0) {
        if (fd >= 0)
            ::close(fd);
        throw std::runtime_error("no free loopback port");
    }
    ::close(fd);
    return ntohs(address.sin_port);
}

// A TCP connection to 127.0.0.1:port with Nagle off, or -1.
int connectLoopback(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return -1;
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        ::close(fd);
        return -1;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

// One client connection speaking the NATS text protocol: INFO, CONNECT, SUB, PUB, MSG,
// PING/PONG, +OK/-ERR. Not thread-safe: each connection is used by one thread.
class NatsConnection {
  public:
    explicit NatsConnection(int port) : fd_(connectLoopback(port)) {
        if (fd_ < 0)
            throw std::runtime_error("cannot connect to nats-server on 127.0.0.1:" +
                                     std::to_string(port));
        const auto info = line(5000);
        if (!info || info->rfind("INFO ", 0) != 0) {
            ::close(fd_);
            throw std::runtime_error("nats-server sent no INFO line");
        }
        info_ = *info;
        write(
            "CONNECT {\"verbose\":false,\"pedantic\":false,\"echo\":false,"
            "\"name\":\"bench_hub\",\"lang\":\"c++\",\"version\":\"1\",\"protocol\":0}\r\n");
        flush();
    }
    ~NatsConnection() { ::close(fd_); }
    NatsConnection(const NatsConnection&) = delete;
    NatsConnection& operator=(const NatsConnection&) = delete;

    const std::string& info() const { return info_; }
    void subscribe(const std::string& subject, int sid) {
        write("SUB " + subject + " " + std::to_string(sid) + "\r\n");
    }
    void publish(const std::string& subject, const Bytes& payload) {
        std::string frame = "PUB " + subject + " " + std::to_string(payload.size()) + "\r\n";
        frame.append(payload.begin(), payload.end());
        frame += "\r\n";
        write(frame);
    }
    // PING, then waits for the PONG: the server has processed everything sent before it
    // (a SUB is in place once flush returns). Messages arriving meanwhile are kept.
    void flush() {
        write("PING\r\n");
        const auto deadline = Clock::now() + 5s;
        const long pongs = pongs_;
        while (pongs_ == pongs) {
            if (Clock::now() > deadline)
                throw std::runtime_error("nats-server did not answer PING within 5 s");
            if (auto m = next(50))
                pending_.push_back(std::move(*m));
        }
    }
    // The next MSG's payload, waiting up to timeoutMs.
    std::optional<Bytes> receive(int timeoutMs) {
        if (!pending_.empty()) {
            Bytes m = std::move(pending_.front());
            pending_.pop_front();
            return m;
        }
        return next(timeoutMs);
    }

  private:
    void write(const std::string& data) {
        std::size_t done = 0;
        while (done < data.size()) {
            const ssize_t n = ::send(fd_, data.data() + done, data.size() - done, MSG_NOSIGNAL);
            if (n < 0 && errno == EINTR)
                continue;
            if (n <= 0)
                throw std::runtime_error("nats-server connection closed while writing");
            done += static_cast<std::size_t>(n);
        }
    }
    // Reads what the socket has, waiting up to timeoutMs; false on timeout.
    bool fill(int timeoutMs) {
        pollfd p{fd_, POLLIN, 0};
        const int ready = ::poll(&p, 1, std::max(0, timeoutMs));
        if (ready <= 0)
            return false;
        char chunk[65536];
        const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
        if (n <= 0)
            throw std::runtime_error("nats-server closed the connection");
        if (start_ > 0 && start_ == buffer_.size()) {
            buffer_.clear();
            start_ = 0;
        } else if (start_ > (1u << 20)) {
            buffer_.erase(0, start_);
            start_ = 0;
        }
        buffer_.append(chunk, static_cast<std::size_t>(n));
        return true;
    }
    static int remainingMs(Clock::time_point deadline) {
        return static_cast<int>(
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count());
    }
    std::optional<std::string> line(int timeoutMs) {
        const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
        for (;;) {
            const auto end = buffer_.find("\r\n", start_);
            if (end != std::string::npos) {
                std::string text = buffer_.substr(start_, end - start_);
                start_ = end + 2;
                return text;
            }
            if (!fill(remainingMs(deadline)))
                return std::nullopt;
        }
    }
    // Handles control lines until a MSG's payload is complete or timeoutMs passes.
    std::optional<Bytes> next(int timeoutMs) {
        const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
        for (;;) {
            const auto end = buffer_.find("\r\n", start_);
            if (end == std::string::npos) {
                if (!fill(remainingMs(deadline)))
                    return std::nullopt;
                continue;
            }
            const std::string head = buffer_.substr(start_, end - start_);
            if (head.rfind("MSG ", 0) == 0) {
                // MSG <subject> <sid> [reply-to] <#bytes>
                const auto space = head.rfind(' ');
                const std::size_t size = std::stoul(head.substr(space + 1));
                if (buffer_.size() < end + 2 + size + 2) {
                    if (!fill(remainingMs(deadline)))
                        return std::nullopt;
                    continue;
                }
                const auto* data = reinterpret_cast<const std::uint8_t*>(buffer_.data()) + end + 2;
                Bytes payload(data, data + size);
                start_ = end + 2 + size + 2;
                return payload;
            }
            start_ = end + 2;
            if (head == "PING")
                write("PONG\r\n");
            else if (head == "PONG")
                ++pongs_;
            else if (head.rfind("-ERR", 0) == 0)
                throw std::runtime_error("nats-server: " + head);
            // +OK and INFO updates need nothing.
        }
    }

    int fd_;
    std::string buffer_;
    std::size_t start_ = 0;
    long pongs_ = 0;
    std::deque<Bytes> pending_;
    std::string info_;
};

// nats-server on a free loopback port (127.0.0.1 only), its output in logPath. Waits,
// bounded, until it accepts a client; tries three ports (another program may take the
// one we picked before the server binds it).
Child startNats(const std::string& program, const std::string& logPath, std::string& version) {
    std::string why;
    for (int attempt = 0; attempt < 3; ++attempt) {
        const int port = freeLoopbackPort();
        const std::string portText = std::to_string(port);
        const pid_t pid = fork();
        if (pid < 0)
            throw std::runtime_error("fork failed");
        if (pid == 0) {
            prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlives the benchmark
            const int log = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0600);
            if (log >= 0) {
                dup2(log, 1);
                dup2(log, 2);
            }
            execl(program.c_str(), program.c_str(), "-a", "127.0.0.1", "-p", portText.c_str(),
                  nullptr);
            _exit(127);
        }
        Child child{pid, {port}};
        const auto deadline = Clock::now() + 10s;
        while (Clock::now() < deadline) {
            int status = 0;
            if (waitpid(pid, &status, WNOHANG) == pid) {
                child.pid = -1;
                std::ifstream log(logPath);
                std::string said, l;
                while (std::getline(log, l) && said.size() < 400)
                    said += (said.empty() ? "" : " | ") + l;
                why = program + " exited at start" + (said.empty() ? "" : ": " + said);
                break;
            }
            try {
                NatsConnection probe(port);
                const auto at = probe.info().find("\"version\":\"");
                if (at != std::string::npos) {
                    const auto from = at + 11;
                    version = probe.info().substr(from, probe.info().find('"', from) - from);
                }
                return child;
            } catch (const std::exception& e) {
                why = e.what();
                std::this_thread::sleep_for(20ms);  // start-up poll, bounded by the deadline
            }
        }
        child.stop();
        if (why.empty())
            why = program + " did not accept within 10 s";
    }
    throw std::runtime_error(why);
}

// Waits until `received` reaches `sent`, at most 3 s.
void drain(int sent, const std::atomic<int>& received) {
    const auto deadline = Clock::now() + 3s;
    while (received < sent && Clock::now() < deadline)
        std::this_thread::yield();
}

// ---- the two measurements every broker gets, one loop each ----

struct RoundTrip {
    double p50us = 0, p99us = 0;
};

// The 32-byte round trip: an echo thread calls echoOnce() (wait up to 50 ms for one message
// on B's side and send it back) until done; the main thread calls send() (A publishes 32
// bytes) and awaitReply() (wait up to 1 s for the echo at A) rttSamples + 200 times, the
// first 200 a warm-up. A lost reply is skipped, not timed.
template <class EchoOnce, class Send, class AwaitReply>
RoundTrip roundTrip(const Settings& settings, EchoOnce echoOnce, Send send, AwaitReply awaitReply) {
    std::atomic<bool> done{false};
    std::thread echo([&] {
        while (!done)
            echoOnce();
    });
    std::vector<double> rtts;
    for (int i = 0; i < settings.rttSamples + 200; ++i) {
        const auto start = Clock::now();
        send();
        if (!awaitReply())
            continue;
        if (i >= 200)
            rtts.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    }
    done = true;
    echo.join();
    return {percentile(rtts, 0.5), percentile(rtts, 0.99)};
}

struct Throughput {
    double perSecond = 0, lossPercent = 0;
    int delivered = 0, sent = 0;
};

// Throughput: one publisher, one subscriber, 64-byte messages as fast as the pair takes
// them without loss: at most kWindow messages in flight (the brokers drop beyond their
// queue bounds, so an unpaced publisher measures drops, not throughput). A reader thread
// calls receiveOne() (wait up to 20 ms; true when a counted 64-byte message came) until
// done; publishOne() sends one and says whether it was accepted (a refused one is retried).
template <class ReceiveOne, class PublishOne>
Throughput throughput(const Settings& settings, ReceiveOne receiveOne, PublishOne publishOne) {
    std::atomic<int> received{0};
    std::atomic<bool> done{false};
    std::thread reader([&] {
        while (!done) {
            if (receiveOne())
                ++received;
        }
    });
    const auto start = Clock::now();
    int sent = 0;
    while (sent < settings.throughputMessages) {
        if (!windowOpens(sent, received))
            break;  // a message was lost: the rest would wait for ever
        if (publishOne())
            ++sent;
    }
    drain(sent, received);
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    done = true;
    reader.join();
    return {received / elapsed, 100.0 * (sent - received) / sent, received.load(), sent};
}

// The image stream: the camera offers the JPEG at settings.fps for settings.seconds while
// four viewers read it and a commander sends a stamped 32-byte command every 10 ms.
// publishFrame() offers one frame; viewerReceives(i) waits up to 20 ms for a frame at
// viewer i (true when one came); commandLatency() waits up to 20 ms for a command at the
// rover (its latency in ms, or nothing); sendCommand() sends one. Fills the frame and
// command rows of f.
template <class PublishFrame, class ViewerReceives, class CommandLatency, class SendCommand>
void imageStream(const Settings& settings, Figures& f, PublishFrame publishFrame,
                 ViewerReceives viewerReceives, CommandLatency commandLatency,
                 SendCommand sendCommand) {
    std::atomic<bool> done{false};
    std::vector<int> frames(4, 0);
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) {
        threads.emplace_back([&, i] {
            while (!done) {
                if (viewerReceives(i))
                    ++frames[i];
            }
        });
    }
    std::vector<double> latencies;
    threads.emplace_back([&] {
        while (!done) {
            if (const std::optional<double> ms = commandLatency())
                latencies.push_back(*ms);
        }
    });
    std::thread commander([&] {
        while (!done) {
            sendCommand();
            std::this_thread::sleep_for(10ms);
        }
    });
    const auto start = Clock::now();
    const auto period = std::chrono::duration<double>(1.0 / settings.fps);
    int offered = 0;
    while (Clock::now() - start < std::chrono::duration<double>(settings.seconds)) {
        publishFrame();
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
}

template <class F>
void setRoundTrip(F& f, const RoundTrip& r) {
    f.rttP50us = r.p50us;
    f.rttP99us = r.p99us;
}

template <class F>
void setThroughput(F& f, const Throughput& t) {
    f.throughput = t.perSecond;
    f.lossPercent = t.lossPercent;
    f.delivered = t.delivered;
    f.sent = t.sent;
}

Figures benchNats(const Settings& settings, pid_t natsPid, int port) {
    Figures f;
    f.imagesMeasured = false;
    f.idleMiB = rssMiB(natsPid, "VmRSS:");
    {
        std::vector<std::unique_ptr<NatsConnection>> clients;
        for (int i = 0; i < 20; ++i) {
            clients.push_back(std::make_unique<NatsConnection>(port));
            clients.back()->subscribe("idle.101", 1);
            clients.back()->flush();
        }
        f.rss20MiB = rssMiB(natsPid, "VmRSS:");
        f.anon20MiB = rssMiB(natsPid, "RssAnon:");
    }
    {
        NatsConnection a(port), b(port);
        a.subscribe("rtt.b2a", 1);
        b.subscribe("rtt.a2b", 1);
        a.flush();
        b.flush();
        setRoundTrip(f, roundTrip(
                            settings,
                            [&] {
                                if (auto m = b.receive(50))
                                    b.publish("rtt.b2a", *m);
                            },
                            [&] { a.publish("rtt.a2b", Bytes(32, 1)); },
                            [&] { return a.receive(1000).has_value(); }));
    }
    {
        NatsConnection pub(port), sub(port);
        sub.subscribe("tp", 1);
        sub.flush();
        const Bytes payload(64, 2);
        setThroughput(f, throughput(
                             settings,
                             [&] {
                                 const auto m = sub.receive(20);
                                 return m && m->size() == 64;
                             },
                             [&] {
                                 pub.publish("tp", payload);
                                 return true;
                             }));
    }
    f.peakMiB = rssMiB(natsPid, "VmHWM:");
    return f;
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
        setRoundTrip(f, roundTrip(
                            settings,
                            [&] {
                                if (auto m = b->receive({}, 50ms))
                                    b->publish(11, 0, std::move(m->payload), Delivery::Reliable);
                            },
                            [&] { a->publish(10, 0, Bytes(32, 1), Delivery::Reliable); },
                            [&] { return a->receive({}, 1s).has_value(); }));
    }
    // Throughput (see throughput()).
    {
        auto pub = hubClient(port, "tp-pub");
        auto sub = hubClient(port, "tp-sub");
        sub->subscribe({12, std::nullopt, ""});
        setThroughput(f,
                      throughput(
                          settings, [&] { return sub->receive({}, 20ms).has_value(); },
                          [&] { return pub->publish(12, 0, Bytes(64, 2), Delivery::Reliable); }));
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
        imageStream(
            settings, f, [&] { camera->publish(301, 0, jpeg, Delivery::LatestOnly); },
            [&](int i) { return viewers[i]->receive({}, 20ms).has_value(); },
            [&]() -> std::optional<double> {
                if (auto m = rover->receive({}, 20ms))
                    return (nowNs() - stampOf(m->payload.data())) / 1e6;
                return std::nullopt;
            },
            [&] { ground->send("rover", 200, 1, stamped(32), Delivery::Reliable); });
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

// ---- the hub through a raw-protocol client ----
// NATS is driven by a minimal client of our own (one blocking socket, no I/O thread); the
// hub's rows use rosa::hub::Client (an I/O thread and an inbox per client). These rows use
// RawPeer instead, the same kind of client as NATS gets, so the broker can be told apart
// from the client library.

std::unique_ptr<rosa::hub::RawPeer> rawHubPeer(int port, const std::string& name) {
    auto peer = std::make_unique<rosa::hub::RawPeer>(
        rosa::Endpoint{"127.0.0.1", static_cast<std::uint16_t>(port)});
    if (!peer->authenticate(kSecret) || peer->registerAs(name) == 0)
        throw std::runtime_error("a raw peer could not join the hub as " + name);
    return peer;
}

void rawPublish(rosa::hub::RawPeer& peer, std::uint16_t major, const Bytes& payload) {
    rosa::hub::wire::MessageBody body;
    body.message.major = major;
    body.message.routing = rosa::hub::Routing::Publish;
    body.message.delivery = rosa::hub::Delivery::Reliable;
    body.message.payload = payload;
    peer.sendFrame(rosa::hub::wire::FrameType::Message, rosa::hub::wire::encode(body));
}

// The next Message frame's payload within timeout (other frames, e.g. heartbeats, skipped).
std::optional<Bytes> rawReceive(rosa::hub::RawPeer& peer, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
        auto frame = peer.readFrame(deadline - Clock::now());
        if (!frame)
            return std::nullopt;
        if (frame->type == rosa::hub::wire::FrameType::Message)
            return rosa::hub::wire::decodeMessage(frame->body).message.payload;
    }
    return std::nullopt;
}

struct RawHubFigures {
    double rttP50us = 0, rttP99us = 0, throughput = 0, lossPercent = 0;
    int delivered = 0, sent = 0;
};

RawHubFigures benchHubRaw(const Settings& settings, int port) {
    RawHubFigures f;
    {
        auto a = rawHubPeer(port, "raw-rtt-a");
        auto b = rawHubPeer(port, "raw-rtt-b");
        if (!a->subscribe({21, std::nullopt, ""}) || !b->subscribe({20, std::nullopt, ""}))
            throw std::runtime_error("a raw peer's subscription was refused");
        const Bytes payload(32, 1);
        setRoundTrip(f, roundTrip(
                            settings,
                            [&] {
                                if (auto m = rawReceive(*b, 50ms))
                                    rawPublish(*b, 21, *m);
                            },
                            [&] { rawPublish(*a, 20, payload); },
                            [&] { return rawReceive(*a, 1000ms).has_value(); }));
    }
    {
        auto pub = rawHubPeer(port, "raw-tp-pub");
        auto sub = rawHubPeer(port, "raw-tp-sub");
        if (!sub->subscribe({22, std::nullopt, ""}))
            throw std::runtime_error("a raw peer's subscription was refused");
        const Bytes payload(64, 2);
        setThroughput(f, throughput(
                             settings,
                             [&] {
                                 const auto m = rawReceive(*sub, 20ms);
                                 return m && m->size() == 64;
                             },
                             [&] {
                                 rawPublish(*pub, 22, payload);
                                 return true;
                             }));
    }
    return f;
}

// ---- the ZeroMQ side ----

struct ZmqSocket {
    void* socket = nullptr;
    // unlimitedHwm: high-water marks of 0, so this socket never drops (see forkZmqProxy).
    ZmqSocket(void* context, int type, const std::string& endpoint, bool unlimitedHwm = false) {
        socket = zmq_socket(context, type);
        int linger = 0;
        zmq_setsockopt(socket, ZMQ_LINGER, &linger, sizeof linger);
        if (unlimitedHwm) {
            const int zero = 0;
            zmq_setsockopt(socket, ZMQ_SNDHWM, &zero, sizeof zero);
            zmq_setsockopt(socket, ZMQ_RCVHWM, &zero, sizeof zero);
        }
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

// One publisher, one subscriber through the proxy at in/out, 64-byte messages, at most
// kWindow in flight; only the 64-byte messages are counted (the join probes are 8 bytes).
Throughput zmqThroughput(void* context, const std::string& in, const std::string& out,
                         const Settings& settings, bool unlimitedHwm) {
    ZmqSocket pub(context, ZMQ_PUB, in, unlimitedHwm), sub(context, ZMQ_SUB, out, unlimitedHwm);
    sub.subscribe('T');
    joinZmq(pub, sub, 'T');
    return throughput(
        settings,
        [&] {
            const auto m = sub.receive(20);
            return m && m->size() == 64;
        },
        [&] {
            pub.send('T', Bytes(64, 2));
            return true;
        });
}

// proxy: libzmq's default high-water marks (every row but throughput); lossFree: high-water
// marks of 0 on the proxy and on the throughput test's sockets (the throughput row).
Figures benchZmq(const Settings& settings, const Bytes& jpeg, const Child& proxy,
                 const Child& lossFree) {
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
        setRoundTrip(f, roundTrip(
                            settings,
                            [&] {
                                if (auto m = bSub.receive(50))
                                    bPub.send('B', *m);
                            },
                            [&] { aPub.send('A', Bytes(32, 1)); },
                            [&] { return aSub.receive(1000).has_value(); }));
    }
    {
        const auto endpoint = [](int port) { return "tcp://127.0.0.1:" + std::to_string(port); };
        const Throughput t = zmqThroughput(context, endpoint(lossFree.ports[0]),
                                           endpoint(lossFree.ports[1]), settings, true);
        setThroughput(f, t);
        const Throughput d = zmqThroughput(context, in, out, settings, false);
        f.defaultHwmThroughput = d.perSecond;
        f.defaultHwmLossPercent = d.lossPercent;
        f.defaultHwmDelivered = d.delivered;
        f.defaultHwmSent = d.sent;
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
        imageStream(
            settings, f, [&] { camera.send('I', jpeg, ZMQ_DONTWAIT); },
            [&](int i) { return viewers[i]->receive(20).has_value(); },
            [&]() -> std::optional<double> {
                if (auto m = rover.receive(20))
                    return (nowNs() - stampOf(m->data())) / 1e6;
                return std::nullopt;
            },
            [&] { ground.send('C', stamped(32)); });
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
    CLI::App app{
        "bench_hub: the rosa hub against a ZeroMQ XPUB/XSUB proxy and a NATS server on "
        "loopback"};
    app.add_option("--seconds", settings.seconds, "Length of the image stream")
        ->capture_default_str()
        ->check(CLI::Range(0.01, 3600.0));
    app.add_option("--rtt-samples", settings.rttSamples, "Round trips measured")
        ->capture_default_str()
        ->check(CLI::Range(1, 10000000));
    app.add_option("--throughput-messages", settings.throughputMessages,
                   "Messages published in the throughput test")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000000));
    app.add_option("--fps", settings.fps, "Frames per second the camera offers")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 1000.0));
    std::string hubProgram = ROSA_HUB_PROGRAM;
    app.add_option("--hub-program", hubProgram, "The hub program to measure")
        ->capture_default_str();
    std::string natsGiven;
    app.add_option("--nats-server", natsGiven,
                   "The nats-server program (default: from PATH or /usr/sbin; skipped if none)");
    CLI11_PARSE(app, argc, argv);
    spdlog::set_level(spdlog::level::warn);
    const std::string natsProgram = findNatsServer(natsGiven);
    if (!natsGiven.empty() && natsProgram.empty()) {
        std::cerr << "bench_hub: --nats-server " << natsGiven << ": not an executable program\n";
        return 2;
    }
    const std::string loadAtStart = loadAverage();

    // Brokers first, before this process starts any thread. Every child is stopped when
    // main returns, however it returns, and dies with this process (PR_SET_PDEATHSIG).
    Child hub, proxy, lossFreeProxy, nats;
    char natsLog[] = "/tmp/bench_hub_nats_XXXXXX";  // nats-server's own output
    const int natsLogFd = mkstemp(natsLog);
    if (natsLogFd >= 0)
        ::close(natsLogFd);
    struct StopAll {
        std::vector<Child*> children;
        std::string log;
        ~StopAll() {
            for (Child* c : children)
                c->stop();
            ::unlink(log.c_str());
        }
    } stopAll{{&hub, &proxy, &lossFreeProxy, &nats}, natsLog};
    std::string natsSkipped, natsVersion;
    try {
        const std::string secretFile = writeSecretFile();
        hub = startHub(hubProgram, secretFile);
        ::unlink(secretFile.c_str());  // read at start-up
        proxy = forkZmqProxy(false);
        lossFreeProxy = forkZmqProxy(true);
        if (natsProgram.empty()) {
            natsSkipped = "nats-server is not installed (apt-get install nats-server)";
        } else {
            try {
                nats = startNats(natsProgram, natsLog, natsVersion);
                ::unlink(natsLog);  // only needed to say why a start failed
            } catch (const std::exception& e) {
                natsSkipped = e.what();
            }
        }
    } catch (const std::exception& e) {
        std::cerr << "bench_hub: " << e.what() << "\n";
        return 1;
    }
    const Bytes jpeg = makeJpeg();
    std::cout << "bench_hub: loopback, " << std::thread::hardware_concurrency() << " cores; JPEG "
              << jpeg.size() / 1024 << " KiB (640x480), offered at " << settings.fps
              << " frames/s for " << settings.seconds << " s; " << settings.rttSamples
              << " round trips; " << settings.throughputMessages << " x 64 B messages\n"
              << "load average (1 / 5 / 15 min) at start: " << loadAtStart << "\n";
    if (natsSkipped.empty())
        std::cout << "NATS: " << natsProgram << " " << natsVersion
                  << " on 127.0.0.1:" << nats.ports[0] << "\n";
    else
        std::cout << "NATS: skipped: " << natsSkipped << "\n";
    std::cout << std::flush;
    Figures h, z, n;
    RawHubFigures hr;
    try {
        h = benchHub(settings, jpeg, hub.pid, hub.ports[0]);
        hr = benchHubRaw(settings, hub.ports[0]);
        z = benchZmq(settings, jpeg, proxy, lossFreeProxy);
        if (natsSkipped.empty())
            n = benchNats(settings, nats.pid, nats.ports[0]);
    } catch (const std::exception& e) {
        std::cerr << "bench_hub: " << e.what() << "\n";
        return 1;
    }
    const std::string loadAtEnd = loadAverage();
    for (Child* c : stopAll.children)
        c->stop();

    const bool haveNats = natsSkipped.empty();
    struct Row {
        std::string name, hub, zmq, nats, target;
    };
    const auto pass = [](bool ok) { return ok ? "ok" : "MISSED"; };
    // The target column compares the hub with ZeroMQ (the baseline) and with NATS.
    const auto versus = [&](const char* op, bool okZmq, bool okNats) {
        std::string t = std::string(op) + " ZeroMQ: " + pass(okZmq);
        if (haveNats)
            t += std::string(", ") + op + " NATS: " + pass(okNats);
        return t;
    };
    const auto natsCell = [&](const std::string& v) { return haveNats ? v : "skipped"; };
    const std::string notRun = haveNats ? "not run" : "skipped";
    const std::vector<Row> rows = {
        {"round trip, 32 B, p50 (us)", fixed(h.rttP50us, 0), fixed(z.rttP50us, 0),
         natsCell(fixed(n.rttP50us, 0)),
         versus("<=", h.rttP50us <= z.rttP50us, h.rttP50us <= n.rttP50us)},
        {"round trip, 32 B, p99 (us)", fixed(h.rttP99us, 0), fixed(z.rttP99us, 0),
         natsCell(fixed(n.rttP99us, 0)),
         versus("<=", h.rttP99us <= z.rttP99us, h.rttP99us <= n.rttP99us)},
        {"throughput, 64 B, 200 in flight, loss-free (msgs/s)", fixed(h.throughput, 0),
         fixed(z.throughput, 0), natsCell(fixed(n.throughput, 0)),
         versus(">=", h.throughput >= z.throughput, h.throughput >= n.throughput)},
        {"  delivered / published", std::to_string(h.delivered) + " / " + std::to_string(h.sent),
         std::to_string(z.delivered) + " / " + std::to_string(z.sent),
         natsCell(std::to_string(n.delivered) + " / " + std::to_string(n.sent)), ""},
        {"  messages lost (%)", fixed(h.lossPercent, 1), fixed(z.lossPercent, 1),
         natsCell(fixed(n.lossPercent, 1)),
         std::string("0: ") +
             pass(h.lossPercent == 0 && z.lossPercent == 0 && (!haveNats || n.lossPercent == 0))},
        {"round trip, 32 B, p50 / p99, hub via a raw client (us)",
         fixed(hr.rttP50us, 0) + " / " + fixed(hr.rttP99us, 0), "", "", ""},
        {"throughput, hub via a raw client (msgs/s)", fixed(hr.throughput, 0), "", "",
         haveNats ? std::string(">= NATS: ") + pass(hr.throughput >= n.throughput) : ""},
        {"  its delivered / published, lost (%)",
         std::to_string(hr.delivered) + " / " + std::to_string(hr.sent) + ", " +
             fixed(hr.lossPercent, 1),
         "", "", ""},
        {"  ZeroMQ at default HWM 1000 (earlier row, msgs/s)", "", fixed(z.defaultHwmThroughput, 0),
         "", ""},
        {"    its delivered / published, lost (%)", "",
         std::to_string(z.defaultHwmDelivered) + " / " + std::to_string(z.defaultHwmSent) + ", " +
             fixed(z.defaultHwmLossPercent, 1),
         "", ""},
        {"JPEG frames/s per healthy viewer, min", fixed(h.fpsMin, 1), fixed(z.fpsMin, 1), notRun,
         std::string(">= 30: ") + pass(h.fpsMin >= 30)},
        {"JPEG frames/s per healthy viewer, mean", fixed(h.fpsMean, 1), fixed(z.fpsMean, 1), notRun,
         ""},
        {"  frames/s offered by the camera", fixed(h.offeredFps, 1), fixed(z.offeredFps, 1), notRun,
         ""},
        {"command latency during images, p50 (ms)", fixed(h.cmdP50ms, 2), fixed(z.cmdP50ms, 2),
         notRun, ""},
        {"command latency during images, p99 (ms)", fixed(h.cmdP99ms, 2), fixed(z.cmdP99ms, 2),
         notRun, std::string("< 5 ms: ") + pass(h.cmdP99ms < 5)},
        {"command latency during images, max (ms)", fixed(h.cmdMaxMs, 2), fixed(z.cmdMaxMs, 2),
         notRun, ""},
        {"  commands measured", std::to_string(h.cmdCount), std::to_string(z.cmdCount), notRun, ""},
        {"stalled viewer's frames dropped (counted)",
         h.stalledDropsKnown ? std::to_string(h.stalledDrops) : "?", "not counted", notRun, ""},
        {"broker RSS before any client (MiB)", fixed(h.idleMiB, 1), fixed(z.idleMiB, 1),
         natsCell(fixed(n.idleMiB, 1)), ""},
        {"broker RSS with 20 clients (MiB)", fixed(h.rss20MiB, 1), fixed(z.rss20MiB, 1),
         natsCell(fixed(n.rss20MiB, 1)), std::string("< 20 MiB: ") + pass(h.rss20MiB < 20)},
        {"  of which private heap (RssAnon, MiB)", fixed(h.anon20MiB, 1), fixed(z.anon20MiB, 1),
         natsCell(fixed(n.anon20MiB, 1)), ""},
        {"broker peak RSS over the run (MiB)", fixed(h.peakMiB, 1), fixed(z.peakMiB, 1),
         natsCell(fixed(n.peakMiB, 1)), ""},
    };
    std::cout << "\n| figure | rosa hub | ZeroMQ XPUB/XSUB | NATS "
              << (haveNats ? natsVersion : "(skipped)")
              << " | target |\n|---|---:|---:|---:|---|\n";
    for (const Row& r : rows) {
        std::cout << "| " << r.name << " | " << r.hub << " | " << r.zmq << " | " << r.nats << " | "
                  << r.target << " |\n";
    }
    std::cout << "\nload average (1 / 5 / 15 min) at start: " << loadAtStart
              << ", at end: " << loadAtEnd << " (2 shared cores: timing rows vary with it)\n";
    return 0;
}
