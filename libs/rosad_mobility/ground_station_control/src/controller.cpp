#include "rosa/ground_station/controller.h"

#include <cmath>

#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/hub_qt/qt_client.h"

namespace rosa::ground_station {

using nlohmann::json;
namespace proto = mobility::protocol;

namespace {
constexpr int kKeepAliveMs = 250;
constexpr int kTrackLimit = 20000;
}  // namespace

Controller::Controller(QObject* parent) : QObject(parent) {
    keepAlive_.setInterval(kKeepAliveMs);
    connect(&keepAlive_, &QTimer::timeout, this, &Controller::sendKeepAlive);
}

Controller::~Controller() {
    disconnectFromHub();
}

bool Controller::connectToHub(const ConnectionSettings& settings) {
    disconnectFromHub();
    settings_ = settings;
    try {
        hub::ClientOptions o;
        o.hub = {settings.host.toStdString(), settings.port};
        o.moduleName = settings.name.toStdString();
        if (settings.secretFile.isEmpty())
            throw std::runtime_error("choose the hub's secret file");
        o.secret = hub::readSecretFile(settings.secretFile.toStdString());
        client_ = std::make_unique<hub::Client>(o);
        client_->connect();
        const std::string rover = settings.rover.toStdString();
        client_->subscribe({msg::MobilityStatus, std::nullopt, rover});
        client_->subscribe({msg::MobilityReply, std::nullopt, rover});
        qtClient_ = std::make_unique<hub_qt::QtClient>(*client_);
        connect(qtClient_.get(), &hub_qt::QtClient::messageReceived, this, &Controller::onMessage);
        connect(qtClient_.get(), &hub_qt::QtClient::linkStateChanged, this,
                &Controller::onLinkState);
    } catch (const std::exception& e) {
        lastError_ = QString::fromStdString(e.what());
        qtClient_.reset();
        client_.reset();
        emit logMessage("connect failed: " + lastError_);
        return false;
    }
    keepAlive_.start();
    emit logMessage(QString("connected to the hub at %1:%2 as %3")
                        .arg(settings.host)
                        .arg(settings.port)
                        .arg(settings.name));
    emit connectionChanged(true);
    return true;
}

void Controller::disconnectFromHub() {
    if (!client_)
        return;
    keepAlive_.stop();
    qtClient_.reset();
    client_->close();
    client_.reset();
    if (linked_) {
        linked_ = false;
        emit roverLinkChanged(false);
    }
    emit connectionChanged(false);
}

bool Controller::connected() const {
    return client_ && client_->connected();
}

bool Controller::send(std::uint16_t minor, json body) {
    if (!client_) {
        lastError_ = "not connected to the hub";
        return false;
    }
    const std::uint64_t id = nextId_++;
    body["command_id"] = id;
    const auto status = client_->send(settings_.rover.toStdString(), msg::MobilityCommand, minor,
                                      hub::Message::bytes(body.dump()));
    if (status != hub::SendStatus::Queued) {
        lastError_ = QString("%1 not delivered to %2: %3")
                         .arg(proto::commandName(minor), settings_.rover, hub::toString(status));
        emit logMessage(lastError_);
        return false;
    }
    if (minor == proto::GetConfig)
        linkRequest_ = id;
    return true;
}

bool Controller::linkRover() {
    return send(proto::GetConfig, json::object());
}
bool Controller::start() {
    return send(proto::Start, json::object());
}
bool Controller::stop() {
    return send(proto::Stop, json::object());
}

bool Controller::drive(const mobility::DriveCommand& command) {
    return send(proto::Drive, mobility::toJson(command));
}

bool Controller::setParameters(const mobility::MobilityParameters& parameters) {
    try {
        parameters.validate();
    } catch (const std::exception& e) {
        lastError_ = e.what();
        return false;
    }
    if (!send(proto::SetParameters, {{"parameters", mobility::toJson(parameters)}}))
        return false;
    linkRover();  // read back what the rover took
    return true;
}

bool Controller::setAccelerations(const mobility::AccelerationSettings& accelerations) {
    try {
        accelerations.validate();
    } catch (const std::exception& e) {
        lastError_ = e.what();
        return false;
    }
    if (!send(proto::SetAccelerations, {{"accelerations", mobility::toJson(accelerations)}}))
        return false;
    linkRover();
    return true;
}

void Controller::sendKeepAlive() {
    if (client_ && client_->connected())
        client_->send(settings_.rover.toStdString(), msg::KeepAlive, proto::Alive, {});
}

void Controller::clearTrack() {
    track_.clear();
    emit statusChanged();
}

std::optional<QPointF> Controller::target() const {
    if (!status_ || !status_->target)
        return std::nullopt;
    return QPointF(status_->target->first, status_->target->second);
}

void Controller::onLinkState(hub::LinkState state) {
    emit logMessage(QString("hub link: %1").arg(hub::toString(state)));
    emit connectionChanged(state == hub::LinkState::Connected);
}

void Controller::onMessage(const hub::Message& message) {
    json body;
    try {
        body = json::parse(message.payloadText());
    } catch (const std::exception&) {
        return;  // not a document: nothing to show
    }
    try {
        if (message.major == msg::MobilityStatus) {
            status_ = proto::statusFromJson(body);
            geofence_ = status_->geofence;
            const QPointF p(status_->pose.x_mm, status_->pose.y_mm);
            if (track_.isEmpty() ||
                std::hypot(track_.back().x() - p.x(), track_.back().y() - p.y()) > 5.0) {
                track_.push_back(p);
                if (track_.size() > kTrackLimit)
                    track_.remove(0, track_.size() - kTrackLimit);
            }
            emit statusChanged();
            return;
        }
        if (message.major != msg::MobilityReply)
            return;
        const auto reply = proto::replyFromJson(message.minor, body);
        if (reply.to != settings_.name.toStdString())
            return;  // someone else's
        if (reply.minor == proto::Config) {
            parameters_ = mobility::parametersFromJson(body.at("parameters"));
            accelerations_ = mobility::accelerationsFromJson(body.at("accelerations"));
            if (body.contains("geofence")) {
                const auto& g = body["geofence"];
                geofence_ = {g.value("centre_x_mm", 0.0), g.value("centre_y_mm", 0.0),
                             g.value("reach_mm", 15000.0)};
            }
            emit configChanged();
            if (!linked_) {
                linked_ = true;
                emit logMessage("link to the rover set up");
                emit roverLinkChanged(true);
            }
            return;
        }
        const QString kind = proto::replyName(reply.minor);
        const QString command = QString::fromStdString(reply.command);
        const QString reason = QString::fromStdString(reply.reason);
        if (reply.minor != proto::Accepted)
            lastReason_ = reason;
        emit logMessage(reason.isEmpty() ? QString("%1: %2").arg(command, kind)
                                         : QString("%1: %2: %3").arg(command, kind, reason));
        emit replyReceived(kind, command, reason);
    } catch (const std::exception& e) {
        emit logMessage(QString("ignored a malformed message from the rover: %1").arg(e.what()));
    }
}

}  // namespace rosa::ground_station
