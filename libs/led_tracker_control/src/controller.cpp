#include "rosa/led_tracker_control/controller.h"

#include <QDateTime>
#include <QDir>
#include <QMetaObject>

#include <spdlog/spdlog.h>

#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "recorded_run.h"
#include "rosa/camera/simulated_camera.h"
#include "rosa/camera/v4l2_camera.h"
#include "rosa/core/atomic_file.h"
#include "rosa/core/message_types.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"
#include "rosa/marker_client/hub_link.h"
#include "rosa/marker_control/controller.h"
#include "rosa/mission/route_runner.h"
#include "rosa/mission/sim_world.h"
#include "rosa/ptu_control/ptu_controller.h"
#include "rosa/scene/renderer.h"

namespace rosa::led_tracker_control {

using namespace std::chrono_literals;
using nlohmann::json;

namespace {

// A camera as the tracker reads it, keeping the newest frame for the view and telling the
// controller when reads fail (an unplugged camera).
class WatchedSource final : public camera::FrameSource {
  public:
    using Seen = std::function<void(const camera::Frame&)>;
    using Failed = std::function<void(const std::string&)>;
    WatchedSource(std::shared_ptr<camera::FrameSource> inner, Seen seen, Failed failed)
        : inner_(std::move(inner)), seen_(std::move(seen)), failed_(std::move(failed)) {}
    std::string description() const override { return inner_->description(); }
    cv::Size frameSize() const override { return inner_->frameSize(); }
    double framesPerSecond() const override { return inner_->framesPerSecond(); }
    TimePoint exposuresEndAfter(TimePoint t, int frames) const override {
        return inner_->exposuresEndAfter(t, frames);
    }
    camera::Frame nextFrame(Duration timeout) override {
        return watch([&] { return inner_->nextFrame(timeout); });
    }
    camera::Frame frameExposedAfter(TimePoint t, Duration timeout, int* dropped) override {
        return watch([&] { return inner_->frameExposedAfter(t, timeout, dropped); });
    }

  private:
    template <typename F>
    camera::Frame watch(F read) {
        try {
            camera::Frame f = read();
            seen_(f);
            return f;
        } catch (const camera::CameraError& e) {
            failed_(e.what());
            throw;
        }
    }
    std::shared_ptr<camera::FrameSource> inner_;
    Seen seen_;
    Failed failed_;
};

// Borrows a camera the simulated world owns.
std::shared_ptr<camera::FrameSource> borrow(camera::FrameSource& source) {
    return std::shared_ptr<camera::FrameSource>(&source, [](camera::FrameSource*) {});
}

}  // namespace

std::vector<std::filesystem::path> defaultCalibrationCandidates(
    const std::filesystem::path& executableDir) {
    const std::filesystem::path name = "thesis-lander.yaml";
    // Normalized: "<bin>/../share" must not need <bin> itself to exist.
    return {
        (executableDir / ROSA_LED_TRACKER_BIN_TO_DATA / "rosa" / "calib" / name).lexically_normal(),
        executableDir / "data" / "calib" / name,
        std::filesystem::path(ROSA_LED_TRACKER_SOURCE_DATA) / "calib" / name};
}

std::optional<std::filesystem::path> findCalibration(
    const std::vector<std::filesystem::path>& candidates) {
    for (const auto& c : candidates) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(c, ec))
            return c;
    }
    return std::nullopt;
}

QString CameraChoice::text() const {
    switch (kind) {
        case Kind::None:
            return QStringLiteral("none");
        case Kind::Simulated:
            return QStringLiteral("simulated lander camera");
        case Kind::Device:
            return QStringLiteral("/dev/video%1").arg(deviceId);
        case Kind::Replay:
            return QStringLiteral("replay of %1").arg(replayFolder);
    }
    return {};
}

LedTrackerController::LedTrackerController(QObject* parent, Clock* clock)
    : QObject(parent), clock_(clock ? clock : &SteadyClock::instance()) {
    ptu_ = std::make_unique<ptu::PtuController>(this, nullptr, ptu::DriverOptions{}, clock_);
    marker_ = std::make_unique<marker_control::MarkerController>(this, clock_);
    connect(ptu_.get(), &ptu::PtuController::errorOccurred, this,
            [this](const QString& message) { report(QStringLiteral("PTU: ") + message); });
    for (auto& cam : cams_)
        cam.fresh = std::make_unique<Freshness>(*clock_, 200ms);
    replayBoard_ = std::make_shared<RecordedBoard>(*clock_);
    // The map's field of view and the overlays follow a pan made from the panel.
    connect(ptu_.get(), &ptu::PtuController::positionChanged, this,
            [this](double pan, double tilt, double, double) {
                checkOverlays(pan, tilt);
                emit ptuMoved();
            });
    // A PTU that went away while the tracker held it: the panel tries again every second.
    ptuRetryTimer_.setInterval(1000);
    connect(&ptuRetryTimer_, &QTimer::timeout, this, [this] { retryPtu(); });
    connect(ptu_.get(), &ptu::PtuController::stateChanged, this,
            [this](ptu::PtuController::State st) {
                if (st == ptu::PtuController::State::Connected) {
                    ptuWanted_.clear();
                    ptuRetryTimer_.stop();
                    // The PTU's failure is no longer true once it answers again.
                    if (lastProblem_.startsWith(QStringLiteral("PTU: "))) {
                        lastProblem_.clear();
                        emit problem(QString());
                    }
                } else if (st == ptu::PtuController::State::Disconnected && !ptuWanted_.isEmpty() &&
                           !loopRunning_) {
                    ptuRetryTimer_.start();
                }
            });
    worker_ = std::thread([this] { workerLoop(); });
    // The views show the newest frame every 200 ms while the tracker does not read them.
    previewTimer_.setInterval(200);
    connect(&previewTimer_, &QTimer::timeout, this, [this] { preview(); });
    previewTimer_.start();
    odometryTimer_.setInterval(250);
    connect(&odometryTimer_, &QTimer::timeout, this, [this] { pollOdometry(); });
    odometryTimer_.start();
}

LedTrackerController::~LedTrackerController() {
    cancel_ = true;
    exportCancel_ = true;
    if (exportThread_.joinable())
        exportThread_.join();
    if (stopHub_ && loopRunning_) {  // a drive under way ends now, not in minutes
        try {
            mobility_client::MobilityLink(*stopHub_).stop();
        } catch (const std::exception&) {
        }
    }
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        jobs_.clear();
    }
    wake_.notify_all();
    if (worker_.joinable())
        worker_.join();
    ptu_.reset();
    marker_.reset();
    for (auto& cam : cams_)
        cam.source.reset();
    stopHub_.reset();
    hub_.reset();
    world_.reset();
}

void LedTrackerController::post(std::function<void()> job) {
    {
        std::lock_guard lock(mutex_);
        jobs_.push_back(std::move(job));
    }
    wake_.notify_one();
}

void LedTrackerController::onUi(std::function<void()> fn) {
    QMetaObject::invokeMethod(this, std::move(fn), Qt::QueuedConnection);
}

void LedTrackerController::workerLoop() {
    for (;;) {
        std::function<void()> job;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
            if (stopping_)
                return;
            job = std::move(jobs_.front());
            jobs_.pop_front();
        }
        try {
            job();
        } catch (const std::exception& e) {
            const QString why = QString::fromStdString(e.what());
            onUi([this, why] { report(why); });
        }
    }
}

void LedTrackerController::setCalibration(const calib::Calibration& calibration,
                                          const QString& file) {
    calibration_ = calibration;
    calibrationFile_ = file;
    hasCalibration_ = true;
}

bool LedTrackerController::loadCalibrationFile(const QString& file) {
    if (phase_ != Phase::Idle) {
        lastError_ = QStringLiteral("stop tracking before changing the calibration");
        return false;
    }
    try {
        setCalibration(calib::loadCalibration(file.toStdString()), file);
        return true;
    } catch (const std::exception& e) {
        lastError_ = QStringLiteral("calibration %1: %2").arg(file, e.what());
        return false;
    }
}

void LedTrackerController::setTrackerSettings(const tracking::TrackerSettings& settings) {
    settings.validate();
    settings_ = settings;
}

cv::Rect LedTrackerController::safeZone() const {
    const cv::Size image = settings_.follow.image, zone = settings_.follow.safeZone;
    return {(image.width - zone.width) / 2, (image.height - zone.height) / 2, zone.width,
            zone.height};
}

QString LedTrackerController::phaseText(Phase phase) {
    switch (phase) {
        case Phase::Idle:
            return QStringLiteral("idle");
        case Phase::Tracking:
            return QStringLiteral("tracking");
        case Phase::Driving:
            return QStringLiteral("driving the route");
        case Phase::Stopping:
            return QStringLiteral("stopping");
    }
    return {};
}

void LedTrackerController::setPhase(Phase phase) {
    if (phase_ == phase)
        return;
    phase_ = phase;
    emit phaseChanged(phase);
}

void LedTrackerController::addStep(const QString& step) {
    steps_.push_back(step);
    while (steps_.size() > 200)
        steps_.pop_front();
    emit stepChanged(step);
}

void LedTrackerController::report(const QString& message) {
    lastProblem_ = message;
    emit problem(message);
}

// --- the simulated world and the hub ----------------------------------------------------

void LedTrackerController::startSimulation(const mission::Route& route,
                                           const std::filesystem::path& secretFile) {
    if (world_)
        throw std::runtime_error("the simulated world is already running");
    std::string secret;
    {
        std::random_device rd;
        for (int i = 0; i < 32; ++i)
            secret.push_back("0123456789abcdef"[rd() % 16]);
    }
    writeFileAtomically(secretFile, secret + "\n", Overwrite::Replace);
    ::chmod(secretFile.c_str(), 0600);
    mission::SimWorldOptions o;
    o.calibration = calibration_;
    o.secret = secret;
    o.roverStart = {route.startXMm, route.startYMm, route.startHeadingDeg};
    world_ = std::make_unique<mission::SimWorld>(o, *clock_);
    const Endpoint hub = world_->hubEndpoint();
    if (!connectHub(QString::fromStdString(hub.host), hub.port,
                    QString::fromStdString(secretFile.string())))
        throw std::runtime_error("the simulated world's hub: " + lastError_.toStdString());
    // The operator's first pointing: at the rover where it starts, before the panel takes
    // the PTU (the simulated world's PTU answers at once).
    {
        const frames::PtuAngles aim = scene::aimAt(
            calibration_, Eigen::Vector3d(route.startXMm, route.startYMm, o.ledHeightMm));
        auto driver = ptu::Driver::openPort(world_->ptuDevice());
        driver->connect();
        driver->moveTo(std::clamp(aim.panDeg, driver->panRange().min, driver->panRange().max),
                       std::clamp(aim.tiltDeg, driver->tiltRange().min, driver->tiltRange().max));
        driver->awaitMotion();
    }
    ptu_->connectTo(QString::fromStdString(world_->ptuDevice()));
    marker_->setMode(marker_control::MarkerController::Mode::Hub);
    marker_->setHubHost(QString::fromStdString(hub.host));
    marker_->setHubPort(hub.port);
    marker_->setSecretFile(QString::fromStdString(secretFile.string()));
    marker_->setTarget(QStringLiteral("rosad"));
    marker_->setModuleName(QStringLiteral("led-tracker-marker"));
    if (!marker_->connectBoard())
        report(QStringLiteral("marker board: ") + marker_->lastError());
    CameraChoice sim;
    sim.kind = CameraChoice::Kind::Simulated;
    connectCamera(Side::Left, sim);
    connectCamera(Side::Right, sim);
}

QString LedTrackerController::hubAddress() const {
    if (hubHost_.isEmpty())
        return {};
    return QStringLiteral("%1:%2").arg(hubHost_).arg(hubPort_);
}

bool LedTrackerController::connectHub(const QString& host, int port, const QString& secretFile) {
    if (phase_ != Phase::Idle) {
        lastError_ = QStringLiteral("stop tracking before changing the hub");
        return false;
    }
    try {
        const std::string secret = hub::readSecretFile(secretFile.toStdString());
        hub::ClientOptions o;
        o.hub = {host.toStdString(), static_cast<std::uint16_t>(port)};
        o.secret = secret;
        o.moduleName = "led-tracker";
        auto client = std::make_unique<hub::Client>(o);
        client->connect();
        o.moduleName = "led-tracker-stop";
        auto stopClient = std::make_unique<hub::Client>(o);
        stopClient->connect();
        // Only the tracking loop uses the link, and it is not running (checked above).
        hub_ = std::move(client);
        // The rover's status reports come to the GUI thread's link: the odometry track.
        stopClient->subscribe({msg::MobilityStatus, std::nullopt, "rosad"});
        stopHub_ = std::move(stopClient);
        hubHost_ = host;
        hubPort_ = port;
        secretFile_ = secretFile;
        emit hubChanged(true);
        return true;
    } catch (const std::exception& e) {
        lastError_ = QStringLiteral("hub %1:%2: %3").arg(host).arg(port).arg(e.what());
        emit hubChanged(false);
        return false;
    }
}

bool LedTrackerController::hubConnected() const {
    return hub_ && hub_->connected();
}

// --- cameras ------------------------------------------------------------------------------

bool LedTrackerController::connectCamera(Side side, const CameraChoice& choice) {
    const int i = index(side);
    if (phase_ != Phase::Idle)
        stopTracking();
    std::shared_ptr<camera::FrameSource> source;
    try {
        const capture::Camera which =
            side == Side::Left ? capture::Camera::Left : capture::Camera::Right;
        switch (choice.kind) {
            case CameraChoice::Kind::None:
                disconnectCamera(side);
                return true;
            case CameraChoice::Kind::Simulated:
                if (!world_)
                    throw std::runtime_error("no simulated world runs (start with --sim)");
                source = borrow(side == Side::Left
                                    ? static_cast<camera::FrameSource&>(world_->leftCamera())
                                    : world_->rightCamera());
                break;
            case CameraChoice::Kind::Device:
                source = std::make_shared<camera::V4l2Camera>(choice.deviceId,
                                                              camera::V4l2Settings{}, *clock_);
                break;
            case CameraChoice::Kind::Replay:
                source = std::make_shared<RecordedCamera>(
                    capture::readCaptureSet(choice.replayFolder.toStdString()), which, replayBoard_,
                    *clock_);
                break;
        }
    } catch (const std::exception& e) {
        lastError_ = QStringLiteral("%1 camera (%2): %3")
                         .arg(side == Side::Left ? "left" : "right", choice.text(), e.what());
        report(lastError_);
        return false;
    }
    // Swapped on the worker, between its reads.
    cams_[i].choice = choice;
    post([this, i, source] {
        onUi([this, i] {
            cams_[i].connected = true;
            cams_[i].problem.clear();
            cams_[i].fresh->reset();
            emit camerasChanged();
        });
        std::lock_guard lock(viewMutex_);
        cams_[i].source = source;
    });
    return true;
}

void LedTrackerController::disconnectCamera(Side side) {
    const int i = index(side);
    if (phase_ != Phase::Idle)
        stopTracking();
    cams_[i].connected = false;
    cams_[i].fresh->reset();
    emit camerasChanged();
    post([this, i] {
        std::lock_guard lock(viewMutex_);
        cams_[i].source.reset();
        cams_[i].view = ViewState{};
    });
}

void LedTrackerController::cameraLost(int side, const QString& why) {
    cancel_ = true;  // at once, on the reading thread: the stop's own error is not the news
    onUi([this, side, why] {
        if (!cams_[side].problem.isEmpty())
            return;
        cams_[side].problem = why;
        cams_[side].connected = false;
        const QString message =
            QStringLiteral("%1 camera lost: %2").arg(side == 0 ? "left" : "right", why);
        emit camerasChanged();
        if (phase_ == Phase::Tracking || phase_ == Phase::Driving) {
            stopTracking();
            report(message + "; tracking stopped");
        } else {
            report(message);
        }
    });
}

SourceStatus LedTrackerController::cameraStatus(Side side) const {
    const Cam& cam = cams_[index(side)];
    SourceStatus st;
    st.frameAge = cam.fresh->age();
    const QString age =
        st.frameAge ? QString::fromStdString(formatAge(*st.frameAge)) : QStringLiteral("-");
    if (!cam.problem.isEmpty()) {
        st.level = SourceStatus::Level::Alarm;
        st.text = cam.problem;
        st.stale = true;
    } else if (!cam.connected) {
        st.text = QStringLiteral("not connected");
    } else if (loopRunning_) {
        // The tracker reads the cameras at its steps only (a drive between stops takes
        // seconds): a failed read is reported at once, so the last read working is news.
        st.level = SourceStatus::Level::Live;
        st.text = QStringLiteral("%1: held by the tracker, last frame %2 ago")
                      .arg(cam.choice.text(), age);
    } else if (!cam.fresh->known()) {
        st.level = SourceStatus::Level::Waiting;
        st.text = QStringLiteral("%1: waiting for the first frame").arg(cam.choice.text());
    } else if (cam.fresh->stale()) {
        st.level = SourceStatus::Level::Waiting;
        st.text = QStringLiteral("%1: no frame for %2").arg(cam.choice.text(), age);
        st.stale = true;
    } else {
        st.level = SourceStatus::Level::Live;
        st.text = cam.choice.text();
    }
    return st;
}

SourceStatus LedTrackerController::ptuStatus() const {
    using State = ptu::PtuController::State;
    SourceStatus st;
    const State state = ptu_->state();
    if (phase_ != Phase::Idle) {
        st.level = SourceStatus::Level::Live;
        st.text = QStringLiteral("held by the tracker (%1)").arg(ptuPort_);
    } else if (!ptuWanted_.isEmpty() && state != State::Connected) {
        st.level = SourceStatus::Level::Alarm;
        st.text = QStringLiteral("the PTU on %1 is gone (%2); retrying every second")
                      .arg(ptuWanted_, ptu_->lastError().isEmpty() ? QStringLiteral("no answer")
                                                                   : ptu_->lastError());
    } else if (state == State::Connected) {
        const auto stale = ptu_->positionStaleAge();
        st.level = stale ? SourceStatus::Level::Waiting : SourceStatus::Level::Live;
        st.text = stale ? QStringLiteral("%1: position %2 old")
                              .arg(ptu_->portPath(), QString::fromStdString(formatAge(*stale)))
                        : ptu_->portPath();
    } else if (state == State::Lost) {
        st.level = SourceStatus::Level::Alarm;
        st.text = ptu_->lastError();
    } else if (state == State::Connecting) {
        st.level = SourceStatus::Level::Waiting;
        st.text = ptu::PtuController::stateText(state);
    } else {
        st.text = ptu_->lastError().isEmpty()
                      ? QStringLiteral("not connected")
                      : QStringLiteral("not connected: %1").arg(ptu_->lastError());
    }
    return st;
}

void LedTrackerController::checkOverlays(double panDeg, double tiltDeg) {
    bool cleared = false;
    {
        std::lock_guard lock(viewMutex_);
        if (!overlayPose_)
            return;
        constexpr double kTurnedDeg = 0.2;  // a few pixels at 640 px over 45 deg
        if (std::abs(panDeg - overlayPose_->first) <= kTurnedDeg &&
            std::abs(tiltDeg - overlayPose_->second) <= kTurnedDeg)
            return;
        for (auto& cam : cams_) {
            if (cam.view.overlayStop > 0)
                cam.view.overlayNote =
                    QStringLiteral("LEDs of stop %1 taken down: the PTU turned since")
                        .arg(cam.view.overlayStop);
            cam.view.seen.clear();
            cam.view.epipolar.clear();
            cam.view.saturated = false;
            cam.view.overlayStop = 0;
        }
        overlayPose_.reset();
        cleared = true;
    }
    if (cleared) {
        emit frameChanged(Side::Left);
        emit frameChanged(Side::Right);
    }
}

void LedTrackerController::retryPtu() {
    if (ptuWanted_.isEmpty() || loopRunning_ ||
        ptu_->state() != ptu::PtuController::State::Disconnected) {
        if (ptuWanted_.isEmpty())
            ptuRetryTimer_.stop();
        return;
    }
    ptu_->connectTo(ptuWanted_);
}

ViewState LedTrackerController::view(Side side) const {
    std::lock_guard lock(viewMutex_);
    return cams_[index(side)].view;
}

void LedTrackerController::updateView(int side, const cv::Mat& image, TimePoint at) {
    {
        std::lock_guard lock(viewMutex_);
        cams_[side].view.image = image;
        cams_[side].view.at = at;
    }
    onUi([this, side] {
        cams_[side].fresh->touch();
        emit frameChanged(static_cast<Side>(side));
    });
}

void LedTrackerController::preview() {
    if (loopRunning_ || previewPending_)
        return;
    previewPending_ = true;
    post([this] {
        previewPending_ = false;
        if (loopRunning_)
            return;
        for (int i = 0; i < 2; ++i) {
            std::shared_ptr<camera::FrameSource> source;
            {
                std::lock_guard lock(viewMutex_);
                source = cams_[i].source;
            }
            if (!source)
                continue;
            try {
                // The newest frame, not the oldest buffered one.
                const TimePoint from = clock_->now() - fromSeconds(1.0 / source->framesPerSecond());
                camera::Frame f = source->frameExposedAfter(from, 1s);
                updateView(i, f.image, f.exposureEnd);
            } catch (const camera::CameraError& e) {
                std::lock_guard lock(viewMutex_);
                if (cams_[i].source == source) {
                    cams_[i].source.reset();
                    cameraLost(i, QString::fromStdString(e.what()));
                }
            }
        }
    });
}

// --- the PTU's owner ----------------------------------------------------------------------

double LedTrackerController::panDeg() const {
    return loopRunning_ ? trackerPan_.load() : ptu_->panDeg();
}

QString LedTrackerController::takePtuFromPanel() {
    const QString port = ptu_->portPath();
    ptu_->disconnectPtu();  // queued on the panel's worker before the tracker opens it
    return port;
}

void LedTrackerController::givePtuToPanel() {
    if (!ptuPort_.isEmpty()) {
        // Until the panel has it again (a PTU killed while the tracker held it), retried.
        ptuWanted_ = ptuPort_;
        ptu_->connectTo(ptuPort_);
    }
    ptuPort_.clear();
}

// --- tracking -----------------------------------------------------------------------------

bool LedTrackerController::readyToTrack() {
    QStringList missing;
    if (phase_ != Phase::Idle)
        missing << QStringLiteral("tracking runs already");
    if (!hasCalibration_)
        missing << QStringLiteral("no calibration is loaded (Settings: Calibration)");
    if (!cams_[0].connected)
        missing << QStringLiteral("the left camera is not connected");
    if (!cams_[1].connected)
        missing << QStringLiteral("the right camera is not connected");
    if (ptu_->state() != ptu::PtuController::State::Connected)
        missing << QStringLiteral("the PTU is not connected");
    const bool replay = cams_[0].choice.kind == CameraChoice::Kind::Replay;
    if (!replay && !hubConnected())
        missing << QStringLiteral("the hub (marker board) is not connected");
    if (missing.isEmpty())
        return true;
    lastError_ = QStringLiteral("cannot track: ") + missing.join(QStringLiteral("; "));
    report(lastError_);
    return false;
}

bool LedTrackerController::startTracking() {
    if (!readyToTrack())
        return false;
    runLoop(std::nullopt, 0);
    return true;
}

bool LedTrackerController::driveRoute(const mission::Route& route, double speedMmS) {
    if (!world_) {
        lastError_ = QStringLiteral("driving a route needs the simulated world (--sim)");
        report(lastError_);
        return false;
    }
    if (route.stops.empty()) {
        lastError_ =
            QStringLiteral("route '%1' has no stops").arg(QString::fromStdString(route.name));
        report(lastError_);
        return false;
    }
    if (!readyToTrack())
        return false;
    runLoop(route, speedMmS);
    return true;
}

void LedTrackerController::stopTracking() {
    if (phase_ == Phase::Idle || phase_ == Phase::Stopping)
        return;
    cancel_ = true;
    setPhase(Phase::Stopping);
    addStep(QStringLiteral("stopping at the next step"));
    if (stopHub_ && phase_ != Phase::Idle) {
        try {
            mobility_client::MobilityLink(*stopHub_).stop();  // ends a drive under way
        } catch (const std::exception& e) {
            report(QStringLiteral("rover stop: %1").arg(e.what()));
        }
    }
}

void LedTrackerController::haltEverything() {
    haltWanted_ = true;
    if (phase_ == Phase::Idle) {
        ptu_->halt();
        if (stopHub_) {
            try {
                mobility_client::MobilityLink(*stopHub_).stop();
            } catch (const std::exception&) {
            }
        }
        haltWanted_ = false;
        return;
    }
    stopTracking();
}

void LedTrackerController::runLoop(std::optional<mission::Route> route, double speedMmS) {
    cancel_ = false;
    haltWanted_ = false;
    loopRunning_ = true;
    failedInARow_ = 0;
    lastProblem_.clear();  // an earlier refusal or failure is not true of this run
    ptuPort_ = takePtuFromPanel();
    setPhase(route ? Phase::Driving : Phase::Tracking);
    addStep(route ? QStringLiteral("driving route %1").arg(QString::fromStdString(route->name))
                  : QStringLiteral("tracking started"));
    std::shared_ptr<camera::FrameSource> left, right;
    {
        std::lock_guard lock(viewMutex_);
        left = cams_[0].source;
        right = cams_[1].source;
    }
    const bool replay = cams_[0].choice.kind == CameraChoice::Kind::Replay;
    const std::string port = ptuPort_.toStdString();
    post([this, left, right, replay, port, route, speedMmS] {
        const auto end = [this](const QString& why) {
            loopRunning_ = false;
            onUi([this, why] {
                if (!why.isEmpty())
                    report(why);
                givePtuToPanel();
                if (haltWanted_)
                    ptu_->halt();
                haltWanted_ = false;
                addStep(QStringLiteral("tracking stopped; the PTU is back on the panel"));
                setPhase(Phase::Idle);
            });
        };
        if (!left || !right) {
            end(QStringLiteral("cannot track: a camera is gone"));
            return;
        }
        std::unique_ptr<ptu::Driver> driver;
        try {
            // The panel's worker lets go of the port first (queued before this job).
            const auto deadline = std::chrono::steady_clock::now() + 3s;
            for (;;) {
                try {
                    driver = ptu::Driver::openPort(port);
                    driver->connect();
                    break;
                } catch (const std::exception&) {
                    if (std::chrono::steady_clock::now() > deadline)
                        throw;
                    std::this_thread::sleep_for(50ms);  // the other owner closing the port
                }
            }
        } catch (const std::exception& e) {
            end(QStringLiteral("the tracker cannot open the PTU on %1: %2")
                    .arg(QString::fromStdString(port), e.what()));
            return;
        }
        WatchedSource watchedLeft(
            left, [this](const camera::Frame& f) { updateView(0, f.image, f.exposureEnd); },
            [this](const std::string& why) { cameraLost(0, QString::fromStdString(why)); });
        WatchedSource watchedRight(
            right, [this](const camera::Frame& f) { updateView(1, f.image, f.exposureEnd); },
            [this](const std::string& why) { cameraLost(1, QString::fromStdString(why)); });
        std::unique_ptr<marker_client::HubMarkerLink> hubMarker;
        marker_client::MarkerLink* marker = replayBoard_.get();
        if (!replay) {
            hubMarker = std::make_unique<marker_client::HubMarkerLink>(*hub_);
            marker = hubMarker.get();
        } else {
            replayBoard_->forget();
        }
        tracking::Tracker tracker(calibration_, watchedLeft, watchedRight, *driver, *marker,
                                  *clock_, settings_);
        tracker.setObserver([this](const std::string& step) {
            const QString s = QString::fromStdString(step);
            onUi([this, s] {
                addStep(s);
                if (s.startsWith(QStringLiteral("following")))
                    ++followSteps_;
            });
        });
        QString why;
        try {
            std::unique_ptr<mobility_client::MobilityLink> rover;
            if (route)
                rover = std::make_unique<mobility_client::MobilityLink>(*hub_, "rosad", *clock_);
            // The stops are run as `rosa mission` runs them; the window's part is the hooks.
            mission::RouteRunnerSettings runSettings;
            runSettings.cruiseMmS = speedMmS;
            mission::RouteHooks hooks;
            hooks.cancelled = [this] { return cancel_.load(); };
            hooks.progress = [this](const mission::RouteProgress& p) {
                const QString text = QString::fromStdString(p.text());
                const QString refused = p.step == mission::RouteStep::DriveFailed
                                            ? QString::fromStdString(p.detail)
                                            : QString();
                onUi([this, text, refused] {
                    addStep(text);
                    if (!refused.isEmpty())
                        report(QStringLiteral("drive: ") + refused);
                });
            };
            ptu::Driver& held = *driver;
            hooks.stopDone = [this, &held](const mission::StopOutcome& outcome) {
                showStop(outcome);
                trackerPan_ = held.position().panDeg;
                onUi([this] { emit ptuMoved(); });
            };
            mission::RouteRunner runner(calibration_, tracker, *driver, rover.get(), hub_.get(),
                                        *clock_, runSettings, std::move(hooks));
            if (route) {
                runner.run(*route);
            } else {
                while (runner.trackHere(std::nullopt))
                    std::this_thread::sleep_for(300ms);  // the thesis's pause between stops
            }
        } catch (const std::exception& e) {
            if (!cancel_)
                why = QStringLiteral("tracking ended: %1").arg(e.what());
        }
        try {
            if (!cancel_ || !haltWanted_)
                marker->allOff();
            if (haltWanted_)
                driver->halt();
        } catch (const std::exception& e) {
            spdlog::warn("led tracker: clean-up after tracking: {}", e.what());
        }
        driver.reset();
        end(why);
    });
}

void LedTrackerController::showStop(const mission::StopOutcome& outcome) {
    const tracking::StopRecord& record = outcome.record;
    showRecord(record);
    if (!record.ok) {
        // A lost camera ends the loop (cameraLost stops it); a stop that fails now and then
        // (the LED out of view) goes on, but not a stop that fails every time.
        const QString why = QString::fromStdString(record.error);
        onUi([this, why] {
            ++failedInARow_;
            if (failedInARow_ >= kMaxFailedStops &&
                (phase_ == Phase::Tracking || phase_ == Phase::Driving)) {
                stopTracking();
                report(QStringLiteral("tracking stopped: %1 stops in a row failed: %2")
                           .arg(failedInARow_)
                           .arg(why));
            } else {
                report(QStringLiteral("stop failed (%1 in a row): %2").arg(failedInARow_).arg(why));
            }
        });
        return;
    }
    const bool published = outcome.fixPublished;
    const QString limit = QString::fromStdString(record.limit);
    const QString time = QDateTime::currentDateTime().toString(QStringLiteral("hh:mm:ss"));
    auto set = std::make_shared<const capture::CaptureSet>(record.captureSet);
    const auto loc = record.localization;
    const double pan = record.after.panDeg, tilt = record.after.tiltDeg;
    onUi([this, loc, time, limit, published, set, pan, tilt] {
        ++stopsTracked_;
        failedInARow_ = 0;
        if (published)
            ++published_;
        captureSets_.push_back(set);
        {
            std::lock_guard lock(viewMutex_);
            for (auto& cam : cams_)
                if (!cam.view.seen.empty() || !cam.view.epipolar.empty())
                    cam.view.overlayStop = stopsTracked_;
        }
        emit frameChanged(Side::Left);  // the views name the new stop now
        emit frameChanged(Side::Right);
        if (!limit.isEmpty())
            report(QStringLiteral("PTU limit: ") + limit);
        for (const auto& [led, r] : loc.leds) {
            if (!r.ok)
                continue;
            FixRow row;
            row.time = time;
            row.stop = stopsTracked_;
            row.led = led;
            row.cameraMm = r.cameraMm;
            row.baseMm = r.baseMm;
            row.residualPx = r.residualPx;
            row.saturated = r.saturated;
            row.panDeg = pan;
            row.tiltDeg = tilt;
            if (led == rosa::Led::Middle && loc.attitude) {
                row.headingDeg = loc.attitude->headingDeg;
                row.inclinationDeg = loc.attitude->inclinationDeg;
            }
            fixes_.push_back(row);
            emit fixAdded(fixes_.size() - 1);
        }
    });
}

void LedTrackerController::showRecord(const tracking::StopRecord& record) {
    std::lock_guard lock(viewMutex_);
    for (auto& cam : cams_) {
        cam.view.seen.clear();
        cam.view.epipolar.clear();
        cam.view.saturated = false;
        cam.view.overlayNote.clear();
        cam.view.overlayStop = 0;
    }
    const ptu::Angles& pose = record.ok ? record.after : record.before;
    overlayPose_ = std::make_pair(pose.panDeg, pose.tiltDeg);
    for (const auto& [led, r] : record.localization.leds) {
        if (r.left.ok()) {
            cams_[0].view.seen.push_back({led, r.left.centroid, r.left.saturated});
            cams_[0].view.saturated |= r.left.saturated;
            if (led == rosa::Led::Middle)
                cams_[1].view.epipolar = epipolarLine(r.left.centroid);
        }
        if (r.right.ok()) {
            cams_[1].view.seen.push_back({led, r.right.centroid, r.right.saturated});
            cams_[1].view.saturated |= r.right.saturated;
        }
    }
    if (record.localization.leds.empty() && record.middleBefore)
        cams_[0].view.seen.push_back({rosa::Led::Middle, *record.middleBefore, false});
}

std::vector<cv::Point2d> LedTrackerController::epipolarLine(cv::Point2d left) const {
    // The ray of the left pixel, each depth carried into the right camera and projected.
    const Eigen::Vector2d n = calibration_.left.undistortToNormalized({left.x, left.y});
    std::vector<cv::Point2d> line;
    for (double z = 300; z <= 30000; z *= 1.15) {
        const Eigen::Vector3d pl(n.x() * z, n.y() * z, z);
        const Eigen::Vector3d pr = calibration_.stereo.R * pl + calibration_.stereo.T;
        if (pr.z() <= 0)
            continue;
        const Eigen::Vector2d px = calibration_.right.project(pr);
        line.emplace_back(px.x(), px.y());
    }
    return line;
}

void LedTrackerController::pollOdometry() {
    if (!stopHub_)
        return;
    std::optional<json> newest;
    while (auto m = stopHub_->receive({msg::MobilityStatus, std::nullopt, "rosad"}, Duration{0})) {
        try {
            newest = json::parse(m->payloadText());
        } catch (const std::exception&) {
        }
    }
    if (!newest || !newest->contains("x_mm") || !newest->contains("y_mm"))
        return;
    const Pose2d p{newest->value("x_mm", 0.0), newest->value("y_mm", 0.0),
                   newest->value("heading_deg", 0.0)};
    // A point every 50 mm of travel is enough for the map.
    if (!odometry_.isEmpty() &&
        std::hypot(p.xMm - odometry_.back().xMm, p.yMm - odometry_.back().yMm) < 50)
        return;
    odometry_.push_back(p);
    emit odometryChanged();
}

// --- export -------------------------------------------------------------------------------

namespace {

using CaptureSets = std::vector<std::shared_ptr<const capture::CaptureSet>>;

// Writes one export into `dir` (must not exist or be empty); `progress(done, total)` after
// each file, `cancelled` asked between them. Throws with what failed.
void writeExport(const std::filesystem::path& dir, const QVector<FixRow>& fixes,
                 const CaptureSets& sets, const std::function<void(int, int)>& progress,
                 const std::function<bool()>& cancelled) {
    namespace fs = std::filesystem;
    if (fs::exists(dir) && !fs::is_empty(dir))
        throw std::runtime_error("the folder " + dir.string() +
                                 " is not empty: an export never overwrites");
    fs::create_directories(dir);
    const int total = 2 + static_cast<int>(sets.size());
    int done = 0;
    const auto step = [&] {
        ++done;
        if (progress)
            progress(done, total);
        if (cancelled && cancelled())
            throw std::runtime_error("cancelled after " + std::to_string(done) + " of " +
                                     std::to_string(total) + " files");
    };
    std::ostringstream csv;
    csv << "time,stop,led,camera_x_mm,camera_y_mm,camera_z_mm,base_x_mm,base_y_mm,"
           "base_z_mm,residual_px,heading_deg,inclination_deg,pan_deg,tilt_deg,saturated\n";
    json rows = json::array();
    csv.setf(std::ios::fixed);
    csv.precision(2);
    for (const FixRow& f : fixes) {
        const char* led = rosa::ledName(f.led);
        csv << f.time.toStdString() << ',' << f.stop << ',' << led << ',' << f.cameraMm.x() << ','
            << f.cameraMm.y() << ',' << f.cameraMm.z() << ',' << f.baseMm.x() << ',' << f.baseMm.y()
            << ',' << f.baseMm.z() << ',' << f.residualPx << ',';
        if (f.headingDeg)
            csv << *f.headingDeg;
        csv << ',';
        if (f.inclinationDeg)
            csv << *f.inclinationDeg;
        csv << ',' << f.panDeg << ',' << f.tiltDeg << ',' << (f.saturated ? 1 : 0) << '\n';
        json r{{"time", f.time.toStdString()},
               {"stop", f.stop},
               {"led", led},
               {"camera_mm", {f.cameraMm.x(), f.cameraMm.y(), f.cameraMm.z()}},
               {"base_mm", {f.baseMm.x(), f.baseMm.y(), f.baseMm.z()}},
               {"residual_px", f.residualPx},
               {"pan_deg", f.panDeg},
               {"tilt_deg", f.tiltDeg},
               {"saturated", f.saturated}};
        if (f.headingDeg)
            r["heading_deg"] = *f.headingDeg;
        if (f.inclinationDeg)
            r["inclination_deg"] = *f.inclinationDeg;
        rows.push_back(r);
    }
    json doc{{"format", "rosa-led-tracker-fixes/1"},
             {"frame", "base (site)"},
             {"stops", static_cast<int>(sets.size())},
             {"fixes", rows}};
    writeFileAtomically(dir / "fixes.csv", csv.str());
    step();
    writeFileAtomically(dir / "fixes.json", doc.dump(2) + "\n");
    step();
    for (std::size_t i = 0; i < sets.size(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "stop-%02zu", i + 1);
        capture::writeCaptureSet(dir / "stops" / name, *sets[i]);
        step();
    }
}

}  // namespace

QString LedTrackerController::newExportFolder(const QString& parent) {
    const QString stamp = QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss"));
    QDir dir(parent);
    if (parent.isEmpty() || !dir.exists()) {
        lastError_ = QStringLiteral("export: the folder %1 does not exist").arg(parent);
        return {};
    }
    QString name = QStringLiteral("led-tracker-") + stamp;
    for (int n = 2; dir.exists(name); ++n)
        name = QStringLiteral("led-tracker-%1-%2").arg(stamp).arg(n);
    return dir.filePath(name);
}

QString LedTrackerController::exportTo(const QString& parent) {
    const QString folder = newExportFolder(parent);
    if (folder.isEmpty())
        return {};
    return exportInto(folder) ? folder : QString();
}

bool LedTrackerController::exportInto(const QString& folder) {
    try {
        writeExport(folder.toStdString(), fixes_, captureSets_, nullptr, nullptr);
        return true;
    } catch (const std::exception& e) {
        lastError_ = QStringLiteral("export: %1").arg(e.what());
        report(lastError_);
        return false;
    }
}

QString LedTrackerController::startExport(const QString& parent) {
    if (exporting_) {
        lastError_ = QStringLiteral("export: an export is being written; wait for it to end");
        return {};
    }
    const QString folder = newExportFolder(parent);
    if (folder.isEmpty())
        return {};
    try {
        // Taken now, so the next export gets another name and no one else writes here.
        std::filesystem::create_directories(folder.toStdString());
    } catch (const std::exception& e) {
        lastError_ = QStringLiteral("export: %1").arg(e.what());
        return {};
    }
    if (exportThread_.joinable())
        exportThread_.join();  // the previous one has ended (exporting_ is false)
    exporting_ = true;
    // Copies of the rows and the sets' handles: tracking may add stops meanwhile.
    exportThread_ = std::thread([this, folder, fixes = fixes_, sets = captureSets_] {
        QString error;
        try {
            writeExport(
                folder.toStdString(), fixes, sets,
                [this](int done, int total) {
                    onUi([this, done, total] { emit exportProgress(done, total); });
                },
                [this] { return exportCancel_.load(); });
        } catch (const std::exception& e) {
            error = QStringLiteral("export into %1: %2").arg(folder, e.what());
        }
        onUi([this, folder, error] {
            exporting_ = false;
            if (!error.isEmpty()) {
                lastError_ = error;
                report(error);
            }
            emit exportFinished(folder, error);
        });
    });
    return folder;
}

}  // namespace rosa::led_tracker_control
