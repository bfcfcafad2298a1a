#pragma once
// The PTU Control window's logic (thesis 3.1.2, Figure 17), without the window: connection,
// raw commands with their replies, moves in degrees, Flush, Reset, Halt, the position read
// back, and the last port remembered. The driver runs on a worker thread, so nothing here
// blocks the caller; results come back as signals on the controller's thread.
//
// The position read back counts as live only while fresh (rosa::Freshness against the poll
// interval, on the injected clock): when the link is lost or the worker is busy for long
// (a reset), positionStaleAge() says how old the shown position is. Halt jumps the queue.

#include <QObject>
#include <QSettings>
#include <QString>
#include <QStringList>
#include <QTimer>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "rosa/core/freshness.h"
#include "rosa/ptu/driver.h"

namespace rosa::ptu {

class PtuController : public QObject {
    Q_OBJECT
  public:
    enum class State {
        Disconnected,  // no port open
        Connecting,    // start-up sequence running
        Connected,     // talking to the PTU
        Lost           // the link went away; retrying every second
    };
    Q_ENUM(State)

    struct PortEntry {
        QString path;
        QString description;
    };

    // `settings` (may be null: the application's default QSettings) keeps the last port;
    // `clock` (may be null: the steady clock) times the position's freshness.
    explicit PtuController(QObject* parent = nullptr, QSettings* settings = nullptr,
                           DriverOptions options = {}, const Clock* clock = nullptr);
    ~PtuController() override;

    static std::vector<PortEntry> availablePorts();
    QString lastPort() const;

    State state() const { return state_; }
    static QString stateText(State state);
    QString portPath() const { return port_; }
    bool busy() const { return busyJobs_ > 0; }
    double panDeg() const { return panDeg_; }
    double tiltDeg() const { return tiltDeg_; }
    double panTargetDeg() const { return panTargetDeg_; }
    double tiltTargetDeg() const { return tiltTargetDeg_; }
    bool moving() const { return panMoving_ || tiltMoving_; }
    bool panMoving() const { return panMoving_; }
    bool tiltMoving() const { return tiltMoving_; }
    AngleRange panRange() const { return panRange_; }
    AngleRange tiltRange() const { return tiltRange_; }
    PtuInfo info() const { return info_; }

    // How often the position is read back while connected (default 250 ms).
    void setPollInterval(int ms);
    // The position's age once it is older than its limit (the poll interval plus its
    // grace); empty while fresh or before the first read.
    std::optional<Duration> positionStaleAge() const;
    const Freshness& positionFreshness() const { return positionFresh_; }
    // The last failure, until the next successful connection ("" when none).
    QString lastError() const { return lastError_; }

  public slots:
    void connectTo(const QString& path);
    void disconnectPtu();
    void sendCommand(const QString& command);  // a raw command from the command window
    // A position outside panRange()/tiltRange() (once known) or NaN is refused with an
    // errorOccurred() naming it and the range; nothing is sent.
    void moveTo(std::optional<double> panDeg, std::optional<double> tiltDeg);
    void movePan(double deg) { moveTo(deg, std::nullopt); }
    void moveTilt(double deg) { moveTo(std::nullopt, deg); }
    void flush();
    void reset();
    void halt();
    // Re-evaluates the position's freshness (every 250 ms; tests call it after advancing
    // a ManualClock): emits freshnessChanged while stale and when that changes.
    void checkFreshness();

  signals:
    void freshnessChanged();
    void stateChanged(rosa::ptu::PtuController::State state);
    // The position read back and the controller's current targets, in degrees.
    void positionChanged(double panDeg, double tiltDeg, double panTargetDeg, double tiltTargetDeg);
    // The resolution, limits or speeds are known (again): after connecting and after a reset.
    void infoChanged();
    // A line for the command window: what was sent ("> PP") and the reply ("< * 22").
    void logLine(const QString& line);
    // A failure the operator should read (refused move, time-out, link lost).
    void errorOccurred(const QString& message);
    void busyChanged(bool busy);
    // A halt was sent: the old targets are void; the next read-back says where it stops.
    void haltSent();

  private:
    using Job = std::function<void()>;
    void post(Job job, bool counted = true, bool first = false);
    void workerLoop();
    void onUi(std::function<void()> fn);
    void setState(State state);
    void poll();
    void publishInfo();
    void handleFailure(const std::exception& e);

    const Clock* clock_;
    Freshness positionFresh_;
    QTimer freshnessTimer_;
    bool wasStale_ = false;
    QString lastError_;
    QSettings* settings_;
    std::unique_ptr<QSettings> ownSettings_;
    DriverOptions options_;
    std::unique_ptr<Driver> driver_;  // used on the worker thread only
    State state_ = State::Disconnected;
    QString port_;
    double panDeg_ = 0, tiltDeg_ = 0, panTargetDeg_ = 0, tiltTargetDeg_ = 0;
    bool panMoving_ = false, tiltMoving_ = false;
    AngleRange panRange_{}, tiltRange_{};
    PtuInfo info_;
    int busyJobs_ = 0;
    bool pollPending_ = false;
    QTimer pollTimer_;
    QTimer retryTimer_;

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<Job> jobs_;
    bool stopping_ = false;
    std::thread worker_;
};

}  // namespace rosa::ptu
