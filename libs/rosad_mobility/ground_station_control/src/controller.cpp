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
constexpr int kFixLimit = 2000;
constexpr auto kStatusPeriod = std::chrono::milliseconds(100);  // rosad's status_period_ms
constexpr double kFarMm = 1e6;  // 1 km: no fix of a rover tethered within 15 m is further

double finiteField(const json& j, const char* name, double limit) {
    if (!j.contains(name) || !j[name].is_number())
        throw std::invalid_argument(std::string("\"") + name + "\" must be a number");
    const double v = j[name].get<double>();
    if (!std::isfinite(v) || std::abs(v) > limit)
        throw std::invalid_argument(std::string("\"") + name + "\" is out of range");
    return v;
}
}  // namespace

void ConnectionSettings::save(QSettings& s) const {
    s.setValue("connection/host", host);
    s.setValue("connection/port", port);
    s.setValue("connection/name", name);
    s.setValue("connection/secretFile", secretFile);
    s.setValue("connection/rover", rover);
}

ConnectionSettings ConnectionSettings::load(QSettings& s) {
    ConnectionSettings c;
    c.host = s.value("connection/host", c.host).toString();
    const int port = s.value("connection/port", c.port).toInt();
    if (port >= 1 && port <= 65535)
        c.port = static_cast<quint16>(port);
    c.name = s.value("connection/name", c.name).toString();
    c.secretFile = s.value("connection/secretFile", c.secretFile).toString();
    c.rover = s.value("connection/rover", c.rover).toString();
    return c;
}

StereoFix stereoFixFromJson(const json& j) {
    if (!j.is_object())
        throw std::invalid_argument("a fix must be a JSON object");
    if (j.value("frame", std::string()) != "site")
        throw std::invalid_argument("\"frame\" must be \"site\"");
    StereoFix f;
    f.at = QPointF(finiteField(j, "x_mm", kFarMm), finiteField(j, "y_mm", kFarMm));
    f.z_mm = finiteField(j, "z_mm", kFarMm);
    if (j.contains("heading_deg") && !j["heading_deg"].is_null())
        f.heading_deg = finiteField(j, "heading_deg", 3600);
    f.time_ms = static_cast<qint64>(finiteField(j, "time_ms", 1e15));
    f.residual_px = finiteField(j, "residual_px", 1e6);
    if (f.residual_px < 0)
        throw std::invalid_argument("\"residual_px\" must not be negative");
    return f;
}

QString Controller::modeTitle(const std::string& mode) {
    static const std::pair<const char*, const char*> titles[] = {
        {"basic", "basic drive"},
        {"straight", "drive straight"},
        {"straight_distance", "drive straight a distance"},
        {"turn", "turn around"},
        {"turn_angle", "turn a given angle"},
        {"arc_to", "go to a point along an arc"},
        {"face", "face point and go"},
    };
    for (const auto& [name, title] : titles)
        if (mode == name)
            return title;
    return QString::fromStdString(mode);
}

Controller::Controller(QObject* parent, const Clock* clock)
    : QObject(parent),
      clock_(clock ? clock : &SteadyClock::instance()),
      statusFresh_(*clock_, kStatusPeriod) {
    keepAlive_.setInterval(kKeepAliveMs);
    connect(&keepAlive_, &QTimer::timeout, this, &Controller::sendKeepAlive);
    freshnessTimer_.setInterval(100);
    connect(&freshnessTimer_, &QTimer::timeout, this, &Controller::checkFreshness);
}

Controller::LinkState Controller::linkState() const {
    if (!client_)
        return LinkState::NotConnected;
    if (!hubLinkUp_)
        return LinkState::HubLost;
    if (!linked_)
        return LinkState::NotLinked;
    return statusFresh_.fresh() ? LinkState::Linked : LinkState::RoverSilent;
}

QString Controller::linkText() const {
    const auto& s = settings_;
    switch (linkState()) {
        case LinkState::NotConnected:
            return lastError_.isEmpty() ? QString("not connected")
                                        : QString("not connected: %1").arg(lastError_);
        case LinkState::HubLost:
            return QString("hub %1:%2 lost; reconnecting").arg(s.host).arg(s.port);
        case LinkState::NotLinked:
            return QString("connected to %1:%2 as %3; %4 not linked yet")
                .arg(s.host)
                .arg(s.port)
                .arg(s.name, s.rover);
        case LinkState::Linked:
            return QString("linked to %1 via %2:%3").arg(s.rover, s.host).arg(s.port);
        case LinkState::RoverSilent: {
            const auto age = statusFresh_.age();
            return age ? QString("%1 not responding: no status for %2")
                             .arg(s.rover, QString::fromStdString(formatAge(*age)))
                       : QString("%1 not responding: no status yet").arg(s.rover);
        }
    }
    return {};
}

std::optional<Duration> Controller::staleStatusAge() const {
    if (!status_ || statusFresh_.fresh())
        return std::nullopt;
    return statusFresh_.age().value_or(Duration::zero());
}

void Controller::checkFreshness() {
    if (statusFresh_.stale())
        cutTrack_ = true;
    updateLinkState();
    if (status_ && !statusFresh_.fresh())
        emit statusChanged();  // the ages shown grow
}

void Controller::updateLinkState() {
    const LinkState now = linkState();
    if (now == shownState_)
        return;
    const LinkState was = shownState_;
    shownState_ = now;
    if (now == LinkState::RoverSilent)
        emit logMessage(linkText());
    else if (now == LinkState::Linked && was == LinkState::RoverSilent) {
        emit logMessage(QString("%1 responding again").arg(settings_.rover));
        linkRover();  // it may have restarted with another configuration
    }
    emit linkStateChanged(now);
}

int Controller::trackPointCount() const {
    int n = 0;
    for (const auto& segment : track_)
        n += segment.size();
    return n;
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
        client_->subscribe({msg::Localization, std::nullopt, ""});
        qtClient_ = std::make_unique<hub_qt::QtClient>(*client_);
        connect(qtClient_.get(), &hub_qt::QtClient::messageReceived, this, &Controller::onMessage);
        connect(qtClient_.get(), &hub_qt::QtClient::linkStateChanged, this,
                &Controller::onLinkState);
    } catch (const std::exception& e) {
        lastError_ = QString::fromStdString(e.what());
        qtClient_.reset();
        client_.reset();
        emit logMessage("connect failed: " + lastError_);
        updateLinkState();
        emit connectionChanged(false);
        return false;
    }
    lastError_.clear();
    if (store_)
        settings.save(*store_);
    hubLinkUp_ = true;
    cutTrack_ = true;
    keepAlive_.start();
    freshnessTimer_.start();
    emit logMessage(QString("connected to the hub at %1:%2 as %3")
                        .arg(settings.host)
                        .arg(settings.port)
                        .arg(settings.name));
    emit connectionChanged(true);
    return true;
}

void Controller::disconnectFromHub() {
    lastError_.clear();
    if (!client_)
        return;
    keepAlive_.stop();
    freshnessTimer_.stop();
    qtClient_.reset();
    client_->close();
    client_.reset();
    hubLinkUp_ = false;
    cutTrack_ = true;
    statusFresh_.reset();
    if (linked_) {
        linked_ = false;
        emit roverLinkChanged(false);
    }
    updateLinkState();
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

void Controller::onStatus(const hub::Message&, const json& body) {
    auto status = proto::statusFromJson(body);
    if (!std::isfinite(status.pose.x_mm) || !std::isfinite(status.pose.y_mm))
        throw std::invalid_argument("the status's pose is not finite");
    status_ = std::move(status);
    geofence_ = status_->geofence;
    if (statusFresh_.stale())
        cutTrack_ = true;
    statusFresh_.touch();
    const QPointF p(status_->pose.x_mm, status_->pose.y_mm);
    if (cutTrack_ || track_.isEmpty()) {
        track_.push_back({p});  // never join across a gap: the rover was not seen there
        cutTrack_ = false;
    } else if (std::hypot(track_.back().back().x() - p.x(), track_.back().back().y() - p.y()) >
               5.0) {
        track_.back().push_back(p);
    }
    while (trackPointCount() > kTrackLimit) {
        track_.front().remove(0);
        if (track_.front().isEmpty())
            track_.remove(0);
    }
    updateLinkState();
    emit statusChanged();
}

void Controller::onFix(const hub::Message& message, const json& body) {
    StereoFix fix = stereoFixFromJson(body);
    fix.sender = QString::fromStdString(message.senderName);
    fixes_.push_back(fix);
    if (fixes_.size() > kFixLimit)
        fixes_.remove(0, fixes_.size() - kFixLimit);
    emit fixesChanged();
}

void Controller::clearTrack() {
    fixes_.clear();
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
    hubLinkUp_ = state == hub::LinkState::Connected;
    if (!hubLinkUp_)
        cutTrack_ = true;
    updateLinkState();
    emit connectionChanged(hubLinkUp_);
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
            onStatus(message, body);
            return;
        }
        if (message.major == msg::Localization) {
            onFix(message, body);
            return;
        }
        if (message.major != msg::MobilityReply)
            return;
        const auto reply = proto::replyFromJson(message.minor, body);
        if (reply.to != settings_.name.toStdString()) {
            // Another program drives the rover: the operator must see that too.
            if (reply.minor != proto::Config)
                emit logMessage(
                    QString("%1's %2: %3%4")
                        .arg(QString::fromStdString(reply.to),
                             QString::fromStdString(reply.command), proto::replyName(reply.minor),
                             reply.reason.empty() ? QString()
                                                  : ": " + QString::fromStdString(reply.reason)));
            return;
        }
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
        emit logMessage(QString("ignored a malformed message from %1: %2")
                            .arg(QString::fromStdString(message.senderName), e.what()));
    }
}

}  // namespace rosa::ground_station
