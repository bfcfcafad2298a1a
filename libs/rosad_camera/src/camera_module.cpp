#include "rosa/rosad_camera/camera_module.h"

#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <condition_variable>
#include <ctime>
#include <mutex>
#include <set>
#include <thread>

#include "rosa/camera_protocol/protocol.h"
#include "rosa/core/message_types.h"
#include "rosa/rosad/wire_text.h"

namespace rosa::rosad_camera {

// The module speaks the camera's hub payloads throughout.
using namespace camera_protocol;
namespace {

using nlohmann::json;

double threadCpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

std::int64_t unixMicros() {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

int intSetting(const json& section, const char* key, int fallback, int low, int high) {
    const auto it = section.find(key);
    if (it == section.end())
        return fallback;
    if (!it->is_number_integer() || it->get<long long>() < low || it->get<long long>() > high)
        throw std::invalid_argument(std::string("camera: \"") + key + "\" must be a whole number " +
                                    std::to_string(low) + ".." + std::to_string(high));
    return it->get<int>();
}

struct Settings {
    StreamSettings defaults;
    int device = 0;
    std::chrono::milliseconds retry{1000};
    std::chrono::milliseconds statusPeriod{1000};
    bool autostart = false;
};

Settings parseSettings(const json& section) {
    static const std::set<std::string> known = {"enabled",   "device",   "width",
                                                "height",    "quality",  "rate_hz",
                                                "autostart", "retry_ms", "status_period_ms"};
    if (!section.is_object())
        throw std::invalid_argument("camera: the section must be a JSON object");
    for (const auto& item : section.items()) {
        if (!known.count(item.key()))
            throw std::invalid_argument("camera: unknown key \"" + item.key() + "\"");
    }
    json streamPart = json::object();
    for (const char* key : {"rate_hz", "width", "height", "quality"}) {
        if (section.contains(key))
            streamPart[key] = section.at(key);
    }
    Settings s;
    s.defaults = settingsFromJson(streamPart, StreamSettings{});
    s.device = intSetting(section, "device", 0, 0, 255);
    s.retry = std::chrono::milliseconds(intSetting(section, "retry_ms", 1000, 50, 60000));
    s.statusPeriod =
        std::chrono::milliseconds(intSetting(section, "status_period_ms", 1000, 100, 60000));
    if (section.contains("autostart")) {
        if (!section.at("autostart").is_boolean())
            throw std::invalid_argument("camera: \"autostart\" must be true or false");
        s.autostart = section.at("autostart").get<bool>();
    }
    return s;
}

// The latest odometry pose, from rosad's own MobilityStatus, on a connection of its own.
class OdometryListener {
  public:
    OdometryListener(hub::ClientOptions options, std::string rover)
        : options_(std::move(options)), rover_(std::move(rover)) {
        if (options_.secret.empty())
            return;
        thread_ = std::thread([this] { connectLoop(); });
    }
    ~OdometryListener() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            quit_ = true;
        }
        changed_.notify_all();
        if (thread_.joinable())
            thread_.join();
        if (client_)
            client_->close();
    }

    FramePose latest() {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!client_)
            return pose_;
        while (auto m = client_->tryReceive({msg::MobilityStatus, std::nullopt, rover_})) {
            try {
                const json j = json::parse(m->payloadText());
                pose_ = {true, j.at("x_mm").get<double>(), j.at("y_mm").get<double>(),
                         j.at("heading_deg").get<double>()};
            } catch (const std::exception& e) {
                spdlog::debug("camera: unreadable MobilityStatus: {}", e.what());
            }
        }
        return pose_;
    }

  private:
    void connectLoop() {
        // rosad is registered before its modules start, so this normally succeeds at
        // once; a hub that went away meanwhile is retried.
        std::unique_lock<std::mutex> lock(mutex_);
        while (!quit_) {
            lock.unlock();
            auto client = std::make_unique<hub::Client>(options_);
            bool ok = false;
            try {
                client->connect();
                client->subscribe({msg::MobilityStatus, std::nullopt, rover_});
                ok = true;
            } catch (const std::exception& e) {
                spdlog::warn("camera: no odometry yet ({}), retrying", e.what());
            }
            lock.lock();
            if (ok) {
                client_ = std::move(client);
                return;
            }
            changed_.wait_for(lock, std::chrono::seconds(1), [this] { return quit_; });
        }
    }

    hub::ClientOptions options_;
    std::string rover_;
    std::mutex mutex_;
    std::condition_variable changed_;
    bool quit_ = false;
    std::unique_ptr<hub::Client> client_;
    FramePose pose_;
    std::thread thread_;
};

// The capture thread: opens the source, grabs at the asked rate, encodes, publishes.
class CaptureWorker {
  public:
    static constexpr int kNice = 10;

    using Publish = std::function<bool(std::vector<std::uint8_t>)>;
    using PoseNow = std::function<FramePose()>;

    CaptureWorker(SourceFactory factory, Clock& clock, Duration retry, Publish publish,
                  PoseNow pose)
        : factory_(std::move(factory)),
          clock_(clock),
          retry_(retry),
          publish_(std::move(publish)),
          pose_(std::move(pose)) {
        status_.source = factory_ ? probeDescription() : "none";
        thread_ = std::thread([this] { run(); });
    }
    ~CaptureWorker() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            quit_ = true;
        }
        changed_.notify_all();
        thread_.join();
    }

    void start(const StreamSettings& settings) {
        std::lock_guard<std::mutex> lock(mutex_);
        reopen_ = reopen_ || !on_ || settings.width != settings_.width ||
                  settings.height != settings_.height;
        settings_ = settings;
        status_.settings = settings;
        on_ = true;
        nextDue_ = clock_.now();
        if (status_.state == "off")
            setState("streaming", "");
        changed_.notify_all();
    }

    void stop() {
        std::lock_guard<std::mutex> lock(mutex_);
        on_ = false;
        setState("off", "");
        changed_.notify_all();
    }

    CameraStatus status() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return status_;
    }
    // Bumped on every change of state or reason: the module publishes at once.
    std::uint64_t version() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return version_;
    }

  private:
    std::string probeDescription() { return factory_()->description(); }

    void setState(const std::string& state, const std::string& reason) {
        if (status_.state != state || status_.reason != reason)
            ++version_;
        status_.state = state;
        status_.reason = reason;
    }

    void run() {
        // Frames are best effort; rosad's loop (commands, the watchdog, the tracks) comes
        // first when the onboard PC is busy. Linux applies a nice value per thread.
        // Not under ThreadSanitizer: its runtime's own locks, held by this thread while
        // it is starved, stall every thread of the process on a loaded machine.
#if !defined(__SANITIZE_THREAD__)
        if (::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), kNice) != 0)
            spdlog::debug("camera: cannot lower the capture thread's priority");
#endif
        std::unique_ptr<FrameSource> source;
        std::unique_lock<std::mutex> lock(mutex_);
        while (!quit_) {
            if (!on_) {
                if (source) {
                    lock.unlock();
                    source->close();  // the camera is turned off
                    source.reset();
                    lock.lock();
                    continue;
                }
                changed_.wait(lock, [this] { return quit_ || on_; });
                continue;
            }
            const TimePoint now = clock_.now();
            if (now < nextDue_) {
                changed_.wait_for(lock, nextDue_ - now);
                continue;
            }
            const StreamSettings settings = settings_;
            const bool reopen = reopen_;
            reopen_ = false;
            lock.unlock();
            const Outcome outcome = captureOnce(source, settings, reopen);
            const double cpu = threadCpuSeconds();
            lock.lock();
            status_.cpuSeconds = cpu;
            const Duration period = fromSeconds(1.0 / settings.rateHz);
            if (!on_)
                continue;
            if (!outcome.error.empty()) {
                ++status_.failures;
                setState("failed", outcome.error);
                nextDue_ = clock_.now() + retry_;
                continue;
            }
            if (outcome.sent)
                ++status_.framesSent;
            status_.sequence = sequence_ - 1;
            status_.deliveredWidth = outcome.width;
            status_.deliveredHeight = outcome.height;
            setState("streaming", outcome.refused);
            // The next frame one period after this one was due; a late frame is not
            // followed by a burst.
            nextDue_ += period;
            if (nextDue_ <= clock_.now())
                nextDue_ = clock_.now() + period;
        }
        lock.unlock();
        if (source)
            source->close();
    }

    struct Outcome {
        std::string error;
        std::string refused;
        bool sent = false;
        int width = 0;
        int height = 0;
    };

    Outcome captureOnce(std::unique_ptr<FrameSource>& source, const StreamSettings& settings,
                        bool reopen) {
        Outcome outcome;
        cv::Mat image;
        try {
            if (!source || reopen) {
                if (source)
                    source->close();
                source = factory_();
                source->open(settings.width, settings.height);
                spdlog::info("camera: {} on at {}x{}", source->description(), settings.width,
                             settings.height);
            }
            image = source->grab();
        } catch (const std::exception& e) {
            if (source) {
                source->close();
                source.reset();
            }
            outcome.error = e.what();
            spdlog::warn("camera: {}; retrying in {} ms", e.what(),
                         std::chrono::duration_cast<std::chrono::milliseconds>(retry_).count());
            return outcome;
        }
        outcome.refused = source->refused();
        FrameHeader header;
        header.captureTimeUs = unixMicros();
        header.pose = pose_();
        header.sequence = sequence_++;
        std::vector<std::uint8_t> jpeg;
        cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, settings.quality});
        header.width = static_cast<std::uint16_t>(image.cols);
        header.height = static_cast<std::uint16_t>(image.rows);
        header.quality = static_cast<std::uint8_t>(settings.quality);
        outcome.width = image.cols;
        outcome.height = image.rows;
        // Not sent while the hub link is down: the frame is lost, as it should be (the
        // sequence shows the gap), and the next one is fresh.
        outcome.sent = publish_(encodeFrame(header, jpeg));
        return outcome;
    }

    SourceFactory factory_;
    Clock& clock_;
    Duration retry_;
    Publish publish_;
    PoseNow pose_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    bool quit_ = false;
    bool on_ = false;
    bool reopen_ = false;
    StreamSettings settings_;
    TimePoint nextDue_{};
    std::uint64_t sequence_ = 0;  // the capture thread's alone
    CameraStatus status_;
    std::uint64_t version_ = 0;
    std::thread thread_;
};

class CameraModule final : public rosad::Module {
  public:
    explicit CameraModule(CameraModuleOptions options) : options_(std::move(options)) {}

    std::string name() const override { return "camera"; }
    std::vector<std::uint16_t> handledMajors() const override { return {msg::CameraCommand}; }

    std::vector<hub::Service> services() const override {
        using Role = hub::Service::Role;
        return {
            {msg::CameraCommand, Start, Role::Accepts, "rover camera: start streaming"},
            {msg::CameraCommand, Stop, Role::Accepts, "rover camera: stop"},
            {msg::CameraImage, Frame, Role::Provides, "rover camera frames (JPEG)"},
            {msg::CameraImage, Status, Role::Provides, "rover camera state"},
        };
    }

    void start(rosad::ModuleContext& context) override {
        const Settings settings = parseSettings(context.config);
        defaults_ = settings.defaults;
        const int device = settings.device;
        const auto retry = settings.retry;
        statusPeriod_ = settings.statusPeriod;
        const bool autostart = settings.autostart;
        SourceFactory factory = options_.source;
        if (!factory) {
            if (context.simulate) {
                if (!context.simulatedRover)
                    throw std::invalid_argument("camera: --sim without a simulated world");
                const rosad::SimulatedRover* world = context.simulatedRover;
                factory = [world] { return makeSimulatedSource(*world); };
            } else {
                factory = [device] { return makeV4l2Source(device); };
            }
        }
        hub_ = &context.hub;
        hub::ClientOptions odometry;
        odometry.hub = options_.hub;
        odometry.secret = options_.secret;
        odometry.moduleName = options_.roverName + ".camera";
        odometry.connectTimeout = std::chrono::seconds(2);
        odometry_ = std::make_unique<OdometryListener>(odometry, options_.roverName);
        worker_ = std::make_unique<CaptureWorker>(
            factory, context.clock, retry,
            [this](std::vector<std::uint8_t> payload) {
                return hub_->publish(msg::CameraImage, Frame, std::move(payload),
                                     hub::Delivery::LatestOnly);
            },
            [this] { return odometry_->latest(); });
        if (autostart)
            worker_->start(defaults_);
    }

    void handle(const hub::Message& message) override {
        switch (message.minor) {
            case Start: {
                StreamSettings settings = defaults_;
                try {
                    const std::string text = message.payloadText();
                    settings = settingsFromJson(text.empty() ? json::object() : json::parse(text),
                                                defaults_);
                } catch (const std::exception& e) {
                    // The message may quote the command's bytes: valid UTF-8 from here on,
                    // so the Status that carries it is always encoded (rosad/wire_text.h).
                    lastRefusal_ = rosad::validUtf8(e.what());
                    spdlog::warn("camera: Start from {} refused: {}",
                                 rosad::dumpSafe(message.senderName), lastRefusal_);
                    publishStatus();
                    return;
                }
                lastRefusal_.clear();
                spdlog::info("camera: started by {} at {} Hz, {}x{}, quality {}",
                             message.senderName, settings.rateHz, settings.width, settings.height,
                             settings.quality);
                worker_->start(settings);
                break;
            }
            case Stop:
                spdlog::info("camera: stopped by {}", message.senderName);
                worker_->stop();
                break;
            case QueryStatus:
                break;
            default:
                spdlog::warn("camera: unknown CameraCommand minor {} from {}", message.minor,
                             message.senderName);
                return;
        }
        publishStatus();
    }

    void tick(TimePoint now) override {
        const std::uint64_t version = worker_->version();
        if (version != publishedVersion_ || now >= nextStatus_) {
            publishedVersion_ = version;
            nextStatus_ = now + statusPeriod_;
            publishStatus();
        }
    }

    void stop() override {
        worker_.reset();  // joins the capture thread, turns the camera off
        odometry_.reset();
    }

    void linkChanged(bool lost) override {
        if (!lost)
            publishStatus();  // the ground sees the state at once when the link is back
    }

  private:
    void publishStatus() {
        CameraStatus status = worker_->status();
        if (!lastRefusal_.empty() && status.state != "failed")
            status.reason = "last Start refused: " + lastRefusal_;
        hub_->publish(msg::CameraImage, Status,
                      hub::Message::bytes(rosad::dumpSafe(statusToJson(status))),
                      hub::Delivery::LatestOnly);
    }

    CameraModuleOptions options_;
    StreamSettings defaults_;
    Duration statusPeriod_ = std::chrono::seconds(1);
    TimePoint nextStatus_{};
    std::uint64_t publishedVersion_ = 0;
    std::string lastRefusal_;
    hub::Client* hub_ = nullptr;
    std::unique_ptr<OdometryListener> odometry_;
    std::unique_ptr<CaptureWorker> worker_;
};

}  // namespace

void checkCameraConfig(const nlohmann::json& section) {
    parseSettings(section);
}

std::unique_ptr<rosad::Module> makeCameraModule(CameraModuleOptions options) {
    return std::make_unique<CameraModule>(std::move(options));
}

}  // namespace rosa::rosad_camera
