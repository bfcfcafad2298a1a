#pragma once
// Marker Control's logic (thesis Figures 27 and 36), QtCore only: the window is a view over
// this object and tests drive it without one. It holds one board link
// (rosa::marker_client::MarkerLink), built from the settings when connecting:
//  - Serial: the board's port and baud (SerialMarkerLink);
//  - Hub: the hub's address, port and secret file, to rosad's marker module (HubMarkerLink).
// Everything after connecting goes through the link's interface, whichever it is.
// The LED states shown are always the board's own replies, never what was asked for.
// They count as live only while fresh: the board's state comes every second (the serial
// link's status poll, rosad's publish period), and once it is older than its limit
// (rosa::Freshness: 1.5 s) responding() is false and a window greys it with its age.

#include <QObject>
#include <QSettings>
#include <QSocketNotifier>
#include <QString>
#include <QTimer>

#include <array>
#include <map>
#include <memory>
#include <optional>

#include "rosa/core/freshness.h"
#include "rosa/marker/messages.h"
#include "rosa/marker/protocol.h"
#include "rosa/marker_client/link.h"

namespace rosa::marker_control {

using marker::BoardState;
using marker::LedState;
using rosa::Led;

class MarkerController : public QObject {
    Q_OBJECT
  public:
    enum class Mode { Serial, Hub };

    // `clock` (default: the steady clock) times the board state's freshness.
    explicit MarkerController(QObject* parent = nullptr, const Clock* clock = nullptr);
    ~MarkerController() override;

    // The connection settings, remembered between runs (keys under "marker/"). A
    // connection that works is saved to the store given to rememberIn().
    void load(QSettings& store);
    void save(QSettings& store) const;
    void rememberIn(QSettings* store) { store_ = store; }

    // Settings, taken when connecting.
    Mode mode() const { return mode_; }
    void setMode(Mode mode) { mode_ = mode; }
    QString port() const { return port_; }
    void setPort(const QString& port) { port_ = port; }
    int baud() const { return baud_; }
    void setBaud(int baud) { baud_ = baud; }
    QString hubHost() const { return hubHost_; }
    void setHubHost(const QString& host) { hubHost_ = host; }
    int hubPort() const { return hubPort_; }
    void setHubPort(int port) { hubPort_ = port; }
    QString secretFile() const { return secretFile_; }
    void setSecretFile(const QString& path) { secretFile_ = path; }
    // The hub module that drives the board (rosad's name); empty: found by discovery.
    QString target() const { return target_; }
    void setTarget(const QString& target) { target_ = target; }
    QString moduleName() const { return moduleName_; }
    void setModuleName(const QString& name) { moduleName_ = name; }

    // Opens the port (Serial: a marker board must answer) or joins the hub (Hub). False
    // with lastError() set when it cannot; nothing stays half open.
    bool connectBoard();
    // The same over a link made elsewhere (any MarkerLink; it is opened here).
    bool connectLink(std::unique_ptr<marker_client::MarkerLink> link);
    void disconnectBoard();
    bool isConnected() const { return connected_; }
    // Serial: the board answers. Hub: rosad reports its board as reachable.
    bool boardReachable() const { return boardReachable_; }
    // Where the board is (the link's words): "/dev/ttyUSB0" or "rosad on 127.0.0.1:5600
    // (board on /dev/...)".
    QString location() const;
    // Connected, the board reachable and its state fresh: what the LEDs show is live.
    bool responding() const;
    // The board state's age once it is stale (connected, nothing for longer than the
    // limit); empty otherwise.
    std::optional<Duration> staleAge() const;
    const Freshness& stateFreshness() const { return fresh_; }
    // Why the board is not reachable, as the worker or rosad reported it; empty if it is.
    QString boardProblem() const { return boardProblem_; }
    // One line for the window: "Connected to ...", "rosad not responding: ...", ...
    QString statusText() const;

    // The board's LEDs as it last reported them.
    BoardState state() const { return state_; }
    LedState led(Led led) const { return state_[led]; }
    // The last failure while it still holds: it is cleared (errorCleared()) when the board
    // responds again after not responding or being unreachable, so a green lamp never
    // stands beside an old red error.
    QString lastError() const { return lastError_; }
    // A hint for what the board does now that an operator may not expect: an LED that is
    // on at brightness 0 gives no light ("Front is on at brightness 0: it gives no light;
    // raise its brightness"). Empty when there is none or the state is not live.
    QString hint() const;
    // Requests sent whose results have not come back.
    int pendingRequests() const { return static_cast<int>(pending_.size()); }
    // A request for this LED is on its way: a state shown now may be older than it, so a
    // view keeps the operator's input until the result comes.
    bool ledPending(Led led) const;

  public slots:
    void setLedOn(rosa::Led led, bool on);
    // While an earlier level for this LED is on its way only the newest waits: a slider
    // dragged across the range never queues hundreds of 60 ms commands.
    void setBrightness(rosa::Led led, int level);
    void refresh();
    // Every LED off (the marker board's "stop").
    void allOff();
    // Re-evaluates the state's freshness against the clock; emits stateChanged while it
    // is stale (its age grows) and when it turns stale. Runs every 250 ms while connected;
    // tests call it after advancing a ManualClock.
    void checkFreshness();

  signals:
    void connectionChanged(bool connected);
    void stateChanged();  // LEDs, reachability or location
    void errorOccurred(const QString& message);
    // lastError() no longer holds (the board responds again): a view clears it.
    void errorCleared();

  private:
    std::unique_ptr<marker_client::MarkerLink> makeLink() const;
    void submit(marker::BoardRequest request);
    void handleEvent(const marker::BoardEvent& event);
    void drain();
    void fail(const QString& message);
    // After a change of responding(): a recovery clears the error that no longer holds.
    void noteResponding();

    const Clock* clock_;
    Freshness fresh_;
    QTimer freshnessTimer_;
    bool wasStale_ = false;
    bool wasResponding_ = false;
    QSettings* store_ = nullptr;
    QString boardProblem_;

    Mode mode_ = Mode::Serial;
    QString port_ = "/dev/ttyUSB0";
    int baud_ = marker::kBaud;
    QString hubHost_ = "127.0.0.1";
    int hubPort_ = 5600;
    QString secretFile_;
    QString target_ = "rosad";
    QString moduleName_ = "marker-control";

    bool connected_ = false;
    bool boardReachable_ = false;
    BoardState state_;
    QString lastError_;
    // Request id -> the LED it sets (empty for a query), until its result.
    std::map<std::uint64_t, std::optional<Led>> pending_;
    std::array<std::optional<std::uint64_t>, rosa::kLedCount> brightnessInFlight_{};
    std::array<std::optional<int>, rosa::kLedCount> brightnessWaiting_{};

    std::unique_ptr<marker_client::MarkerLink> link_;
    std::unique_ptr<QSocketNotifier> notifier_;
};

}  // namespace rosa::marker_control
