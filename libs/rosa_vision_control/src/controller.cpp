#include "rosa/rosa_vision/controller.h"

#include <algorithm>

#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/hub_qt/qt_client.h"

namespace rosa::vision {

using nlohmann::json;
namespace cam = rosad_camera;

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
        client->subscribe({msg::CameraImage, std::nullopt, rover_.toStdString()});
        client_ = std::move(client);
    } catch (const std::exception& e) {
        fail(QString("Cannot join the hub at %1:%2: %3")
                 .arg(hubHost_)
                 .arg(hubPort_)
                 .arg(QString::fromStdString(e.what())));
        return false;
    }
    qtClient_ = std::make_unique<hub_qt::QtClient>(
        *client_, hub::Filter{msg::CameraImage, std::nullopt, rover_.toStdString()});
    connect(qtClient_.get(), &hub_qt::QtClient::messageReceived, this,
            &VisionController::onMessage);
    connect(qtClient_.get(), &hub_qt::QtClient::linkStateChanged, this,
            &VisionController::onLinkState);
    linkUp_ = true;
    lastError_.clear();
    lampTimer_.start();
    setLamp(Lamp::Waiting);
    sendCommand(cam::QueryStatus, json::object());
    emit connectionChanged(true);
    return true;
}

void VisionController::disconnectHub() {
    if (!client_)
        return;
    lampTimer_.stop();
    qtClient_.reset();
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

bool VisionController::sendCommand(std::uint16_t minor, const json& body) {
    if (!client_)
        return false;
    const auto status = client_->send(rover_.toStdString(), msg::CameraCommand, minor,
                                      hub::Message::bytes(body.dump()));
    if (status != hub::SendStatus::Queued) {
        fail(QString("Cannot reach the rover daemon '%1' through the hub: %2")
                 .arg(rover_, hub::toString(status)));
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
    if (!sendCommand(cam::Start, {{"rate_hz", rateHz_}}))
        return false;
    receiving_ = true;
    dropped_ = 0;
    lastSequence_.reset();
    recent_.clear();
    lastFrameAt_ = clock_.now();  // stale counts from Start until the first frame
    emit receivingChanged(true);
    setLamp(Lamp::Waiting);
    return true;
}

void VisionController::stopReceiving() {
    if (!receiving_)
        return;
    sendCommand(cam::Stop, json::object());
    receiving_ = false;
    emit receivingChanged(false);
    setLamp(client_ ? Lamp::Waiting : Lamp::Off);
}

Duration VisionController::staleAfter() const {
    return std::max<Duration>(std::chrono::milliseconds(1500), fromSeconds(3.0 / rateHz_));
}

double VisionController::framesPerSecond() const {
    if (recent_.size() < 2)
        return 0;
    const double span = toSeconds(recent_.back() - recent_.front());
    return span > 0 ? (recent_.size() - 1) / span : 0;
}

void VisionController::setLamp(Lamp lamp) {
    if (lamp == lamp_)
        return;
    lamp_ = lamp;
    emit statsChanged();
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
    setLamp(framesReceived_ > 0 && lastSequence_ ? Lamp::Live : Lamp::Waiting);
}

void VisionController::onLinkState(hub::LinkState state) {
    const bool up = state == hub::LinkState::Connected;
    if (up && !linkUp_ && receiving_) {
        // The camera module keeps streaming across a lost link, but a rosad that restarted
        // meanwhile has its camera off: asking again costs nothing.
        linkUp_ = true;
        sendCommand(cam::Start, {{"rate_hz", rateHz_}});
    }
    linkUp_ = up;
    checkLink();
}

void VisionController::onMessage(const hub::Message& message) {
    if (message.minor == cam::Status) {
        try {
            cameraStatus_ = cam::statusFromJson(json::parse(message.payloadText()));
            emit statsChanged();
        } catch (const std::exception& e) {
            fail(QString("Unreadable camera status from %1: %2")
                     .arg(QString::fromStdString(message.senderName), e.what()));
        }
        return;
    }
    if (message.minor != cam::Frame || !receiving_)
        return;
    try {
        onFrame(cam::decodeFrame(message.payload));
    } catch (const cam::FrameError& e) {
        fail(QString("Unreadable frame from %1: %2")
                 .arg(QString::fromStdString(message.senderName), e.what()));
    }
}

void VisionController::onFrame(CameraFrame frame) {
    const TimePoint now = clock_.now();
    const std::uint64_t sequence = frame.header.sequence;
    if (lastSequence_ && sequence > *lastSequence_ + 1)
        dropped_ += sequence - *lastSequence_ - 1;
    lastSequence_ = sequence;
    ++framesReceived_;
    lastFrameAt_ = now;
    recent_.push_back(now);
    while (recent_.size() > 2 && now - recent_.front() > std::chrono::seconds(2))
        recent_.pop_front();
    const auto nowUs = std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
    latencyMs_ = static_cast<double>(nowUs - frame.header.captureTimeUs) / 1000.0;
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
