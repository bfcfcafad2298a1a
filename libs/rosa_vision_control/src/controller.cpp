#include "rosa/rosa_vision_control/controller.h"

#include <algorithm>
#include <variant>

#include "rosa/hub/server.h"
#include "rosa/hub_qt/qt_client.h"

namespace rosa::vision {

const char* toString(Lamp lamp) {
    switch (lamp) {
        case Lamp::Off:
            return "off";
        case Lamp::Waiting:
            return "waiting";
        case Lamp::Live:
            return "live";
        case Lamp::Stale:
            return "stale";
        case Lamp::Lost:
            return "lost";
    }
    return "off";
}

VisionController::VisionController(QObject* parent, QSettings* settings, Clock& clock)
    : QObject(parent), settings_(settings), clock_(clock) {
    if (!settings_) {
        ownSettings_ =
            std::make_unique<QSettings>(QStringLiteral("ROSA"), QStringLiteral("ROSA Vision"));
        settings_ = ownSettings_.get();
    }
    hubHost_ = settings_->value("hub/host", hubHost_).toString();
    hubPort_ = settings_->value("hub/port", hubPort_).toInt();
    secretFile_ = settings_->value("hub/secret_file", secretFile_).toString();
    rover_ = settings_->value("hub/rover", rover_).toString();
    moduleName_ = settings_->value("hub/module_name", moduleName_).toString();
    rateHz_ = settings_->value("stream/rate_hz", rateHz_).toDouble();
    imageBase_ = settings_->value("store/base", imageBase_).toString();
    storeFolder_ = settings_->value("store/folder", storeFolder_).toString();
    storeImages_ = settings_->value("store/enabled", storeImages_).toBool();
    show_ = settings_->value("view/show", show_).toBool();
    lampTimer_.setInterval(250);
    connect(&lampTimer_, &QTimer::timeout, this, &VisionController::checkLink);
}

VisionController::~VisionController() {
    disconnectHub();
}

void VisionController::save() {
    settings_->setValue("hub/host", hubHost_);
    settings_->setValue("hub/port", hubPort_);
    settings_->setValue("hub/secret_file", secretFile_);
    settings_->setValue("hub/rover", rover_);
    settings_->setValue("hub/module_name", moduleName_);
    settings_->setValue("stream/rate_hz", rateHz_);
    settings_->setValue("store/base", imageBase_);
    settings_->setValue("store/folder", storeFolder_);
    settings_->setValue("store/enabled", storeImages_);
    settings_->setValue("view/show", show_);
}

void VisionController::setImageBase(const QString& v) {
    imageBase_ = v;
    store_.reset();  // the next store scans the folder for this base
    save();
}

void VisionController::setStoreFolder(const QString& v) {
    storeFolder_ = v;
    store_.reset();
    save();
}

void VisionController::setStoreImages(bool on) {
    storeImages_ = on;
    if (!on)
        storeError_.clear();
    store_.reset();
    save();
    emit statsChanged();
}

void VisionController::fail(const QString& message) {
    lastError_ = message;
    emit errorOccurred(message);
}

bool VisionController::connectHub() {
    disconnectHub();
    try {
        if (secretFile_.isEmpty())
            throw std::runtime_error("choose the hub's secret file");
        if (hubPort_ < 1 || hubPort_ > 65535)
            throw std::runtime_error("the hub port must be 1..65535");
        hub::ClientOptions options;
        options.hub = {hubHost_.toStdString(), static_cast<std::uint16_t>(hubPort_)};
        options.secret = hub::readSecretFile(secretFile_.toStdString());
        options.moduleName = moduleName_.toStdString();
        options.backoffMax = std::chrono::seconds(1);  // frames come back soon after the hub
        auto client = std::make_unique<hub::Client>(options);
        client->connect();
        auto camera = std::make_unique<camera_client::CameraClient>(*client, rover_.toStdString());
        camera->subscribe();
        client_ = std::move(client);
        camera_ = std::move(camera);
    } catch (const std::exception& e) {
        fail(QString("Cannot join the hub at %1:%2: %3")
                 .arg(hubHost_)
                 .arg(hubPort_)
                 .arg(QString::fromStdString(e.what())));
        return false;
    }
    qtClient_ = std::make_unique<hub_qt::QtClient>(*client_, camera_->filter());
    connect(qtClient_.get(), &hub_qt::QtClient::messageReceived, this,
            &VisionController::onMessage);
    connect(qtClient_.get(), &hub_qt::QtClient::linkStateChanged, this,
            &VisionController::onLinkState);
    linkUp_ = true;
    lastError_.clear();
    lampTimer_.start();
    setLamp(Lamp::Waiting);
    command([&] { camera_->queryStatus(); });
    emit connectionChanged(true);
    return true;
}

void VisionController::disconnectHub() {
    if (!client_)
        return;
    lampTimer_.stop();
    qtClient_.reset();
    camera_.reset();
    client_->close();
    client_.reset();
    const bool wasReceiving = receiving_;
    receiving_ = false;
    linkUp_ = false;
    setLamp(Lamp::Off);
    if (wasReceiving)
        emit receivingChanged(false);
    emit connectionChanged(false);
}

bool VisionController::command(const std::function<void()>& send) {
    if (!camera_)
        return false;
    try {
        send();
    } catch (const std::exception& e) {
        QString reason = QString::fromStdString(e.what());
        if (!reason.isEmpty())
            reason[0] = reason[0].toUpper();
        fail(reason);
        return false;
    }
    return true;
}

bool VisionController::startReceiving() {
    if (!client_) {
        fail("Connect to the hub first");
        return false;
    }
    if (!(rateHz_ >= 0.1 && rateHz_ <= 30)) {
        fail("The frame rate must be 0.1..30 per second");
        return false;
    }
    if (!command([&] { camera_->start(rateHz_); }))
        return false;
    receiving_ = true;
    recent_.clear();
    lastFrameAt_ = clock_.now();  // stale counts from Start until the first frame
    lastAskedAt_ = lastFrameAt_;
    emit receivingChanged(true);
    setLamp(Lamp::Waiting);
    return true;
}

void VisionController::stopReceiving() {
    if (!receiving_)
        return;
    command([&] { camera_->stop(); });
    receiving_ = false;
    emit receivingChanged(false);
    setLamp(client_ ? Lamp::Waiting : Lamp::Off);
}

Duration VisionController::staleAfter() const {
    return std::max<Duration>(std::chrono::milliseconds(1500), fromSeconds(3.0 / rateHz_));
}

Duration VisionController::restartEvery() const {
    return std::max<Duration>(std::chrono::seconds(1), staleAfter());
}

std::optional<Duration> VisionController::frameStaleAge() const {
    if (!lastFrame_ || !lastFrameCameAt_ || lamp_ == Lamp::Live)
        return std::nullopt;
    return clock_.now() - *lastFrameCameAt_;
}

double VisionController::framesPerSecond() const {
    // Only a live stream has a rate: a stale one, a lost hub or a stopped camera shows 0,
    // not the rate it had before.
    if (lamp_ != Lamp::Live || recent_.size() < 2 || clock_.now() - recent_.back() > staleAfter())
        return 0;
    const double span = toSeconds(recent_.back() - recent_.front());
    return span > 0 ? (recent_.size() - 1) / span : 0;
}

void VisionController::setLamp(Lamp lamp) {
    if (lamp == lamp_) {
        // The figures and the old frame's age shown change with time while not Live.
        if (lamp != Lamp::Live && lastFrame_)
            emit statsChanged();
        return;
    }
    const bool live = lamp == Lamp::Live;
    lamp_ = lamp;
    if (live && !lastError_.isEmpty()) {
        // Frames arrive again: what went wrong before is no longer true.
        lastError_.clear();
        emit errorCleared();
    }
    emit statsChanged();
    emit frameChanged();  // the picture is greyed, or in colour again
}

void VisionController::askAgain(TimePoint now) {
    if (!camera_ || !receiving_ || !linkUp_)
        return;
    if (lastAskedAt_ && now - *lastAskedAt_ < restartEvery())
        return;
    lastAskedAt_ = now;
    ++restarts_;
    try {
        camera_->start(rateHz_);
    } catch (const std::exception&) {
        // rosad is not on the hub (yet): the lamp says Stale, the next tick asks again.
    }
}

void VisionController::checkLink() {
    if (!client_) {
        setLamp(Lamp::Off);
        return;
    }
    if (!linkUp_) {
        setLamp(Lamp::Lost);
        return;
    }
    if (!receiving_) {
        setLamp(Lamp::Waiting);
        return;
    }
    const TimePoint now = clock_.now();
    if (lastFrameAt_ && now - *lastFrameAt_ > staleAfter()) {
        setLamp(Lamp::Stale);
        return;
    }
    setLamp(camera_->stats().framesReceived > 0 ? Lamp::Live : Lamp::Waiting);
}

void VisionController::onLinkState(hub::LinkState state) {
    const bool up = state == hub::LinkState::Connected;
    if (up && !linkUp_ && receiving_) {
        // The camera module keeps streaming across a lost link, but a rosad that restarted
        // meanwhile has its camera off: asking again costs nothing.
        linkUp_ = true;
        command([&] { camera_->start(rateHz_); });
    }
    linkUp_ = up;
    checkLink();
}

void VisionController::onMessage(const hub::Message& message) {
    if (!camera_)
        return;
    camera_client::CameraEvent event;
    try {
        event = camera_->handle(message);
    } catch (const camera_protocol::FrameError& e) {
        fail(QString("Unreadable frame from %1: %2")
                 .arg(QString::fromStdString(message.senderName), e.what()));
        return;
    } catch (const std::exception& e) {
        fail(QString("Unreadable camera status from %1: %2")
                 .arg(QString::fromStdString(message.senderName), e.what()));
        return;
    }
    if (auto* status = std::get_if<CameraStatus>(&event)) {
        // Receiving, yet the camera says it is off, and it counts its frames from 0
        // again (fewer sent than it said before, or an older sequence than the last frame
        // shown), or it never sent this viewer one: rosad restarted with its camera off.
        // Ask again, no faster than restartEvery(), so the stream resumes on its own. A
        // camera another viewer stopped keeps its counts and stays off.
        const bool restarted = status->state == "off" &&
                               ((cameraStatus_ && status->framesSent < cameraStatus_->framesSent) ||
                                (lastFrame_ && status->sequence < lastFrame_->header.sequence) ||
                                stats().framesReceived == 0);
        cameraStatus_ = std::move(*status);
        if (receiving_ && restarted)
            askAgain(clock_.now());
        emit statsChanged();
    } else if (auto* frame = std::get_if<CameraFrame>(&event)) {
        onFrame(std::move(*frame));
    }
}

void VisionController::onFrame(CameraFrame frame) {
    const TimePoint now = clock_.now();
    lastFrameAt_ = now;
    lastFrameCameAt_ = now;
    recent_.push_back(now);
    while (recent_.size() > 2 && now - recent_.front() > std::chrono::seconds(2))
        recent_.pop_front();
    if (storeImages_)
        storeFrame(frame);
    lastFrame_ = std::move(frame);
    checkLink();
    emit frameChanged();
    emit statsChanged();
}

void VisionController::storeFrame(const CameraFrame& frame) {
    try {
        if (!store_)
            store_ =
                std::make_unique<ImageStore>(storeFolder_.toStdString(), imageBase_.toStdString());
        lastStored_ = QString::fromStdString(store_->store(frame.jpeg).string());
        ++stored_;
        storeError_.clear();
    } catch (const std::exception& e) {
        // Shown, and receiving goes on: the next frame tries again.
        storeError_ = QString("Not stored: %1").arg(QString::fromStdString(e.what()));
    }
}

}  // namespace rosa::vision
