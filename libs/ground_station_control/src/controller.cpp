#include "rosa/ground_station_control/controller.h"

#include <cmath>

#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/hub_qt/qt_client.h"

namespace rosa::ground_station {

using nlohmann::json;
namespace proto = mobility::protocol;

namespace {
constexpr int kPollMs = 50;
constexpr int kTrackLimit = 20000;
constexpr int kFixLimit = 2000;
constexpr auto kStatusPeriod = proto::kStatusPeriod;
constexpr double kFarMm = 1e6;
// A position that moved more than this across a gap in the status is told, not drawn.
constexpr double kJumpMm = 100;  // 1 km: no fix of a rover tethered within 15 m is further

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
    pollTimer_.setInterval(kPollMs);
    connect(&pollTimer_, &QTimer::timeout, this, &Controller::pollRover);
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

void Controller::setMessage(const QString& text) {
    message_ = text;
    messageAt_ = clock_->now();
    messageOld_ = false;
}

void Controller::markMessageOld() {
    if (message_.isEmpty() || messageOld_)
        return;
    messageOld_ = true;
}

std::optional<Duration> Controller::messageAge() const {
    if (message_.isEmpty() || !messageOld_)
        return std::nullopt;
    return clock_->now() - messageAt_;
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
    if (now == LinkState::RoverSilent) {
        emit logMessage(linkText());
        if (!silentSince_)
            silentSince_ = clock_->now();
    } else if (now == LinkState::Linked && was == LinkState::RoverSilent) {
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
        mobility_client::ClientOptions mo;
        mo.rover = settings.rover.toStdString();
        mo.keepAlives = mobility_client::KeepAlives::Always;  // the operator drives
        rover_ = std::make_unique<mobility_client::MobilityClient>(*client_, *clock_, mo);
        rover_->subscribe();
        client_->subscribe({msg::Localization, std::nullopt, ""});
        qtClient_ = std::make_unique<hub_qt::QtClient>(*client_);
        connect(qtClient_.get(), &hub_qt::QtClient::messageReceived, this, &Controller::onMessage);
        connect(qtClient_.get(), &hub_qt::QtClient::linkStateChanged, this,
                &Controller::onLinkState);
    } catch (const std::exception& e) {
        lastError_ = QString::fromStdString(e.what());
        qtClient_.reset();
        rover_.reset();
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
    pollTimer_.start();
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
    pollTimer_.stop();
    freshnessTimer_.stop();
    qtClient_.reset();
    rover_.reset();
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

template <typename Command>
bool Controller::send(Command command) {
    if (!client_ || !rover_) {
        lastError_ = "not connected to the hub";
        return false;
    }
    try {
        command(*rover_);
    } catch (const mobility_client::LinkError& e) {
        lastError_ = QString::fromStdString(e.what());
        emit logMessage(lastError_);
        return false;
    }
    return true;
}

bool Controller::linkRover() {
    return send([](auto& rover) { rover.getConfig(); });
}
bool Controller::start() {
    return send([](auto& rover) { rover.start(); });
}
bool Controller::stop() {
    return send([](auto& rover) { rover.stop(); });
}

bool Controller::drive(const mobility::DriveCommand& command) {
    return send([&](auto& rover) { rover.drive(command); });
}

bool Controller::setParameters(const mobility::MobilityParameters& parameters) {
    try {
        parameters.validate();
    } catch (const std::exception& e) {
        lastError_ = e.what();
        return false;
    }
    if (!send([&](auto& rover) { rover.setParameters(parameters); }))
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
    if (!send([&](auto& rover) { rover.setAccelerations(accelerations); }))
        return false;
    linkRover();
    return true;
}

void Controller::pollRover() {
    if (!rover_)
        return;
    rover_->poll();
    onRoverEvents();
}

void Controller::onStatus() {
    auto status = *rover_->status();
    if (!std::isfinite(status.pose.x_mm) || !std::isfinite(status.pose.y_mm))
        throw std::invalid_argument("the status's pose is not finite");
    const bool afterGap = statusFresh_.stale() || cutTrack_;
    if (afterGap && status_ && statusFresh_.known())
        poseBeforeGap_ = QPointF(status_->pose.x_mm, status_->pose.y_mm);
    status_ = std::move(status);
    geofence_ = status_->geofence;
    if (statusFresh_.stale())
        cutTrack_ = true;
    // The rover's own words: a new stop reason is news; the same one again is not.
    if (status_->last_stop_reason != lastStopReason_) {
        lastStopReason_ = status_->last_stop_reason;
        if (!lastStopReason_.empty() && status_->state != "moving")
            setMessage(QString::fromStdString(lastStopReason_));
    }
    if (status_->state == "moving")
        markMessageOld();
    if (afterGap && poseBeforeGap_) {
        // Back after a gap somewhere else: say so, never just jump (a restarted rosad
        // starts again at its start pose).
        const QPointF now(status_->pose.x_mm, status_->pose.y_mm);
        const double jump =
            std::hypot(now.x() - poseBeforeGap_->x(), now.y() - poseBeforeGap_->y());
        if (jump > kJumpMm) {
            const QString gap =
                silentSince_
                    ? QString(" after %1 silent")
                          .arg(QString::fromStdString(formatAge(clock_->now() - *silentSince_)))
                    : QString();
            const QString text =
                QString(
                    "%1 back%2: its position jumped %3 m, (%4, %5) -> (%6, %7) mm (a "
                    "restarted rosad starts at its start pose); new track segment")
                    .arg(settings_.rover, gap)
                    .arg(jump / 1000.0, 0, 'f', 2)
                    .arg(poseBeforeGap_->x(), 0, 'f', 0)
                    .arg(poseBeforeGap_->y(), 0, 'f', 0)
                    .arg(now.x(), 0, 'f', 0)
                    .arg(now.y(), 0, 'f', 0);
            emit logMessage(text);
            setMessage(text);
        }
        poseBeforeGap_.reset();
    }
    if (afterGap)
        silentSince_.reset();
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

void Controller::onRoverEvents() {
    using Kind = mobility_client::Event::Kind;
    for (const auto& e : rover_->takeEvents()) {
        const QString command = QString::fromStdString(e.command);
        const QString reason = QString::fromStdString(e.reason);
        if (e.kind == Kind::OtherClient) {
            // Another program drives the rover: the operator must see that too.
            emit logMessage(QString("%1's %2: %3%4")
                                .arg(QString::fromStdString(e.to), command,
                                     mobility_client::toString(e.otherKind),
                                     reason.isEmpty() ? QString() : ": " + reason));
            continue;
        }
        if (e.kind == Kind::Config) {
            const auto& config = *rover_->config();
            parameters_ = config.parameters;
            accelerations_ = config.accelerations;
            geofence_ = config.geofence;
            emit configChanged();
            if (!linked_) {
                linked_ = true;
                emit logMessage("link to the rover set up");
                emit roverLinkChanged(true);
            }
            continue;
        }
        const QString kind = mobility_client::toString(e.kind);
        if (e.kind != Kind::Accepted)
            lastReason_ = reason;
        if (e.kind == Kind::Accepted)
            markMessageOld();  // a new command: the rover's earlier words are history
        else if (!reason.isEmpty())
            setMessage(QString("%1: %2: %3").arg(command, kind, reason));
        emit logMessage(reason.isEmpty() ? QString("%1: %2").arg(command, kind)
                                         : QString("%1: %2: %3").arg(command, kind, reason));
        emit replyReceived(kind, command, reason);
    }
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
            if (!rover_)
                return;
            if (!rover_->handle(message))
                throw std::invalid_argument("not a mobility status document");
            onStatus();
            return;
        }
        if (message.major == msg::Localization) {
            onFix(message, body);
            return;
        }
        if (message.major != msg::MobilityReply || !rover_)
            return;
        rover_->handle(message);
        onRoverEvents();
    } catch (const std::exception& e) {
        emit logMessage(QString("ignored a malformed message from %1: %2")
                            .arg(QString::fromStdString(message.senderName), e.what()));
    }
}

}  // namespace rosa::ground_station
