#pragma once
// The Ground Station's logic (thesis Figures 21-25), QtCore only: connect to the hub, set
// up the link to the rover, start, stop, the seven drive modes, parameters and
// accelerations, live status and the track for the map. The window (apps/ground_station)
// is a view over this object; tests drive it without the window.
//
// Link set-up: after connecting, linkRover() asks the rover daemon for its configuration;
// the link is up when that answer arrives. While connected, a keep-alive goes to the rover
// every 250 ms (its watchdog stops the tracks when they stop coming).

#include <QObject>
#include <QPointF>
#include <QString>
#include <QTimer>
#include <QVector>

#include <memory>
#include <optional>

#include "rosa/hub/client.h"
#include "rosa/mobility/drive_modes.h"
#include "rosa/mobility/protocol.h"

namespace rosa::hub_qt {
class QtClient;
}

namespace rosa::ground_station {

struct ConnectionSettings {
    QString host = "127.0.0.1";
    quint16 port = 5600;
    QString name = "ground-station";  // this program's hub module name
    QString secretFile;
    QString rover = "rosad";  // the rover daemon's module name
};

class Controller : public QObject {
    Q_OBJECT
  public:
    explicit Controller(QObject* parent = nullptr);
    ~Controller() override;

    // Connects (blocking up to 3 s). False with lastError() set when it fails.
    bool connectToHub(const ConnectionSettings& settings);
    void disconnectFromHub();
    bool connected() const;
    bool roverLinked() const { return linked_; }
    const ConnectionSettings& settings() const { return settings_; }
    // The settings the next connection dialog shows.
    void setSettings(const ConnectionSettings& settings) { settings_ = settings; }

    // Commands; false (and the reason in lastError()) when not sent. The rover's answer
    // arrives as replyReceived().
    bool linkRover();
    bool start();
    bool stop();  // always sent at once when connected
    bool drive(const mobility::DriveCommand& command);
    bool setParameters(const mobility::MobilityParameters& parameters);
    bool setAccelerations(const mobility::AccelerationSettings& accelerations);

    const std::optional<mobility::protocol::Status>& status() const { return status_; }
    const mobility::MobilityParameters& parameters() const { return parameters_; }
    const mobility::AccelerationSettings& accelerations() const { return accelerations_; }
    mobility::Geofence geofence() const { return geofence_; }
    // Where the rover has been (global frame, mm), oldest first.
    const QVector<QPointF>& track() const { return track_; }
    void clearTrack();
    // The target of the running mode 6 or 7, if any.
    std::optional<QPointF> target() const;
    QString lastError() const { return lastError_; }
    // The last refusal or end-of-motion reason the rover gave.
    QString lastReason() const { return lastReason_; }

  signals:
    void connectionChanged(bool connected);
    void roverLinkChanged(bool linked);
    void statusChanged();
    void configChanged();
    // kind: accepted, refused, done, stopped; command: drive, stop, ...
    void replyReceived(const QString& kind, const QString& command, const QString& reason);
    void logMessage(const QString& text);

  private:
    bool send(std::uint16_t minor, nlohmann::json body);
    void onMessage(const hub::Message& message);
    void onLinkState(hub::LinkState state);
    void sendKeepAlive();

    ConnectionSettings settings_;
    std::unique_ptr<hub::Client> client_;
    std::unique_ptr<hub_qt::QtClient> qtClient_;
    QTimer keepAlive_;
    bool linked_ = false;
    std::uint64_t nextId_ = 1;
    std::uint64_t linkRequest_ = 0;
    std::optional<mobility::protocol::Status> status_;
    mobility::MobilityParameters parameters_;
    mobility::AccelerationSettings accelerations_;
    mobility::Geofence geofence_;
    QVector<QPointF> track_;
    QString lastError_;
    QString lastReason_;
};

}  // namespace rosa::ground_station
