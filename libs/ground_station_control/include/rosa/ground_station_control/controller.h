#pragma once
// The Ground Station's logic (thesis Figures 21-25), QtCore only: connect to the hub, set
// up the link to the rover, start, stop, the seven drive modes, parameters and
// accelerations, live status and the track for the map. The window (apps/ground_station)
// is a view over this object; tests drive it without the window.
//
// The rover protocol (command ids, keep-alives, reply matching, time-outs, decoding the
// status) is rosa::mobility_client::MobilityClient's; this object feeds it the hub's
// messages, polls it every 50 ms and turns its events into signals and log lines.
//
// Link set-up: after connecting, linkRover() asks the rover daemon for its configuration;
// the link is up when that answer arrives. While connected, keep-alives go to the rover
// every 200 ms on the injected clock (its watchdog stops the tracks when they stop coming).
//
// Nothing stale is shown as live: the rover's status comes every 100 ms, and once it is
// older than its limit (rosa::Freshness: 400 ms) linkState() is RoverSilent and the window
// greys every value with its age. A track is cut where the status stopped, so the map
// never draws a line the rover did not drive. Time comes from the injected clock;
// checkFreshness() runs every 100 ms and tests call it after advancing a ManualClock.

#include <QObject>
#include <QPointF>
#include <QSettings>
#include <QString>
#include <QTimer>
#include <QVector>

#include <memory>
#include <optional>

#include "rosa/core/freshness.h"
#include "rosa/hub/client.h"
#include "rosa/mobility_client/mobility_client.h"
#include "rosa/mobility_protocol/drive_command.h"
#include "rosa/mobility_protocol/messages.h"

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

    // Remembered between runs (keys under "connection/").
    void save(QSettings& settings) const;
    static ConnectionSettings load(QSettings& settings);
};

// A stereo fix from the lander (hub major Localization, docs/operator/ground-station.md).
struct StereoFix {
    QPointF at;  // global frame, mm
    double z_mm = 0;
    std::optional<double> heading_deg;
    double residual_px = 0;
    qint64 time_ms = 0;
    QString sender;
};
// Decodes {"frame":"site","x_mm","y_mm","z_mm","heading_deg"(optional),"time_ms",
// "residual_px"}; throws std::invalid_argument naming what is wrong.
StereoFix stereoFixFromJson(const nlohmann::json& j);

class Controller : public QObject {
    Q_OBJECT
  public:
    enum class LinkState {
        NotConnected,  // no hub (lastError() says why when a connection failed)
        HubLost,       // the hub link dropped; the client is reconnecting
        NotLinked,     // on the hub, the rover has not answered the link request yet
        Linked,        // the rover's status is fresh
        RoverSilent    // linked, but no status for longer than its limit
    };
    Q_ENUM(LinkState)

    // `clock` (default: the steady clock) times the status's freshness.
    explicit Controller(QObject* parent = nullptr, const Clock* clock = nullptr);
    ~Controller() override;

    // Connects (blocking up to 3 s). False with lastError() set when it fails.
    bool connectToHub(const ConnectionSettings& settings);
    void disconnectFromHub();
    bool connected() const;
    bool roverLinked() const { return linked_; }
    LinkState linkState() const;
    // One line for the window: "linked to rosad via 127.0.0.1:5600", "rosad not responding:
    // no status for 3.2 s", "not connected: module name ... is taken", ...
    QString linkText() const;
    // The status's age when it is stale (the window greys the values); empty otherwise.
    std::optional<Duration> staleStatusAge() const;
    const Freshness& statusFreshness() const { return statusFresh_; }
    const ConnectionSettings& settings() const { return settings_; }
    // The settings the next connection dialog shows.
    void setSettings(const ConnectionSettings& settings) { settings_ = settings; }
    // Where a connection that worked is remembered (may be null: nowhere).
    void rememberIn(QSettings* store) { store_ = store; }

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
    // Where the rover has been (global frame, mm), oldest first, cut into segments where
    // the status stopped coming (the rover may have moved, or rosad restarted, meanwhile).
    const QVector<QVector<QPointF>>& track() const { return track_; }
    int trackPointCount() const;
    void clearTrack();
    // Stereo fixes from the lander, oldest first (at most 2000).
    const QVector<StereoFix>& fixes() const { return fixes_; }
    // The target of the running mode 6 or 7, if any.
    std::optional<QPointF> target() const;
    QString lastError() const { return lastError_; }
    // The last refusal or end-of-motion reason the rover gave.
    QString lastReason() const { return lastReason_; }
    // "Last message" of the window: the rover's last refusal, a new stop reason in its
    // status, or what happened to the link (rosad back with its position jumped). It is
    // current until something newer is true: a command accepted, the rover moving again;
    // then messageAge() says how old it is and a view greys it. (A silent rover is said by
    // the link line, not here: the rover's last words stay its last words.)
    QString message() const { return message_; }
    // The message's age once it is old; empty while it is current (or there is none).
    std::optional<Duration> messageAge() const;

    // What an operator reads for a drive mode's JSON name: "straight_distance" ->
    // "drive straight a distance".
    static QString modeTitle(const std::string& mode);

  public slots:
    // Lets the mobility client send due keep-alives and time out unanswered commands (a
    // 50 ms timer calls it; tests call it after advancing a ManualClock).
    void pollRover();
    // Re-evaluates the status's freshness against the clock (emits linkStateChanged and
    // a log line when the rover falls silent or comes back).
    void checkFreshness();

  signals:
    void connectionChanged(bool connected);
    void roverLinkChanged(bool linked);
    void linkStateChanged(rosa::ground_station::Controller::LinkState state);
    void fixesChanged();
    void statusChanged();
    void configChanged();
    // kind: accepted, refused, done, stopped, "no answer" (none within the reply time-out);
    // command: drive, stop, ...
    void replyReceived(const QString& kind, const QString& command, const QString& reason);
    void logMessage(const QString& text);

  private:
    // Runs one of the mobility client's commands; false (lastError()) when not sent.
    template <typename Command>
    bool send(Command command);
    void onMessage(const hub::Message& message);
    void onLinkState(hub::LinkState state);
    void onStatus();
    void onRoverEvents();
    void onFix(const hub::Message& message, const nlohmann::json& body);
    void updateLinkState();
    void setMessage(const QString& text);
    void markMessageOld();

    const Clock* clock_;
    QSettings* store_ = nullptr;
    Freshness statusFresh_;
    QTimer freshnessTimer_;
    LinkState shownState_ = LinkState::NotConnected;
    bool hubLinkUp_ = false;
    bool cutTrack_ = true;  // the next status starts a new segment
    QVector<StereoFix> fixes_;
    ConnectionSettings settings_;
    std::unique_ptr<hub::Client> client_;
    std::unique_ptr<mobility_client::MobilityClient> rover_;
    std::unique_ptr<hub_qt::QtClient> qtClient_;
    QTimer pollTimer_;
    bool linked_ = false;
    std::optional<mobility::protocol::Status> status_;
    mobility::MobilityParameters parameters_;
    mobility::AccelerationSettings accelerations_;
    mobility::Geofence geofence_;
    QVector<QVector<QPointF>> track_;
    QString lastError_;
    QString lastReason_;
    QString message_;
    TimePoint messageAt_{};
    bool messageOld_ = false;
    std::string lastStopReason_;  // the status's, to tell a new one from the same
    // The last pose seen before the status stopped coming, and since when it was silent.
    std::optional<QPointF> poseBeforeGap_;
    std::optional<TimePoint> silentSince_;
};

}  // namespace rosa::ground_station
