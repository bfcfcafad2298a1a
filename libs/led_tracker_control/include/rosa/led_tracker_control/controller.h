#pragma once
// The LED Tracker's logic (thesis 5.3, Figure 54; docs/operator/led-tracker.md) without the
// window: the two lander cameras (a Linux device id, the simulated lander cameras, or a
// recorded capture set), the PTU (a PtuController the embedded PTU panel drives), the marker
// board through the hub (a MarkerController), the tracking loop at each stop, the fixes
// published through the hub, and the export of the fixes and the capture sets.
//
// Threads: everything that blocks (frames, the PTU during tracking, the marker board, the
// rover) runs on one worker thread owned here; results come back to this object's thread
// as queued calls, so the window never blocks. The PTU has one owner at a time: the
// PtuController (by hand) while idle, the tracker while tracking. Starting tracking hands
// the port to the tracker; stopping it (or "take over by hand") ends the loop at its next
// step and hands the port back to the PtuController.

#include <QObject>
#include <QString>
#include <QTimer>
#include <QVector>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "rosa/calib/calibration.h"
#include "rosa/capture/capture_set.h"
#include "rosa/core/clock.h"
#include "rosa/core/freshness.h"
#include "rosa/core/led.h"
#include "rosa/mission/routes.h"
#include "rosa/tracking/tracker.h"

namespace rosa::ptu {
class PtuController;
}
namespace rosa::marker_control {
class MarkerController;
}
namespace rosa::mission {
class SimWorld;
struct StopOutcome;
}  // namespace rosa::mission
namespace rosa::camera {
class FrameSource;
}
namespace rosa::hub {
class Client;
}

namespace rosa::led_tracker_control {

class RecordedBoard;  // src/recorded_run.h

enum class Side { Left = 0, Right = 1 };

struct CameraChoice {
    enum class Kind { None, Simulated, Device, Replay };
    Kind kind = Kind::None;
    int deviceId = 0;      // Device: /dev/video<id>
    QString replayFolder;  // Replay: a capture set folder (docs/capture-format.md)
    QString text() const;  // "simulated left camera", "/dev/video1", "replay of DIR"
};

// One LED seen in one camera, for the overlays.
struct Seen {
    rosa::Led led = rosa::Led::Middle;
    cv::Point2d centroid;
    bool saturated = false;
};

// What one view shows: the newest frame and what was found in it.
struct ViewState {
    cv::Mat image;  // 8-bit grey; empty before the first frame
    TimePoint at{};
    std::vector<Seen> seen;
    // Right view: the epipolar line of the left camera's middle-LED detection (a polyline
    // through the depths 0.3-30 m, lens distortion applied).
    std::vector<cv::Point2d> epipolar;
    bool saturated = false;  // a detected LED clipped, or the frame has many 255 pixels
    int overlayStop = 0;     // the stop `seen` and `epipolar` were found at (0: none)
    // Why the last fix's overlays were taken down ("the PTU turned after stop 3"), until
    // the next fix.
    QString overlayNote;
};

struct FixRow {
    QString time;  // hh:mm:ss
    int stop = 0;  // the loop's stop number
    rosa::Led led = rosa::Led::Middle;
    Eigen::Vector3d cameraMm = Eigen::Vector3d::Zero();
    Eigen::Vector3d baseMm = Eigen::Vector3d::Zero();
    double residualPx = 0;
    std::optional<double> headingDeg, inclinationDeg;
    double panDeg = 0, tiltDeg = 0;
    bool saturated = false;
};

struct Pose2d {
    double xMm = 0, yMm = 0, headingDeg = 0;
};

// What a lamp and its tooltip say about a camera or the PTU now (the window maps the level
// to its ConnectionLamp): Off not connected, Waiting connected but nothing fresh yet,
// Live, Alarm failed or lost (the text says why and what happens next).
struct SourceStatus {
    enum class Level { Off, Waiting, Live, Alarm };
    Level level = Level::Off;
    QString text;
    // A camera: its view's frame is not live and must be shown as such (greyed, with the
    // STALE or LOST banner), with its age.
    bool stale = false;
    std::optional<Duration> frameAge;
};

// The calibration files the LED Tracker looks for when none is given, in order: the
// install prefix's data dir (<bin>/../share/rosa/calib, as `cmake --install` lays it out),
// data/calib next to the executable, then the source tree's data/calib (a build tree).
std::vector<std::filesystem::path> defaultCalibrationCandidates(
    const std::filesystem::path& executableDir);
// The first of `candidates` that exists; empty when none does.
std::optional<std::filesystem::path> findCalibration(
    const std::vector<std::filesystem::path>& candidates);

class LedTrackerController : public QObject {
    Q_OBJECT
  public:
    enum class Phase { Idle, Tracking, Driving, Stopping };
    Q_ENUM(Phase)

    // `clock` (null: the steady clock) times the tracker, the freshness and the fixes.
    explicit LedTrackerController(QObject* parent = nullptr, Clock* clock = nullptr);
    ~LedTrackerController() override;

    ptu::PtuController* ptu() const { return ptu_.get(); }
    marker_control::MarkerController* marker() const { return marker_.get(); }

    // The lander's calibration (the epipolar line, the tracker, the simulated world).
    // Tracking is refused until one is set.
    void setCalibration(const calib::Calibration& calibration, const QString& file = {});
    // Loads `file`; false with lastError() naming the file and what is wrong with it.
    bool loadCalibrationFile(const QString& file);
    bool hasCalibration() const { return hasCalibration_; }
    QString calibrationFile() const { return calibrationFile_; }
    const calib::Calibration& calibration() const { return calibration_; }
    void setTrackerSettings(const tracking::TrackerSettings& settings);
    const tracking::TrackerSettings& trackerSettings() const { return settings_; }

    // In-process simulated world (hub, rosad --sim, PTU on a pty, two cameras), the rover
    // at the route's start; then the hub, the PTU, the marker board and both cameras are
    // connected to it. Throws with the part that failed. `secretFile`: where the hub's
    // secret is written (mode 600) for other programs to join.
    void startSimulation(const mission::Route& route, const std::filesystem::path& secretFile);
    mission::SimWorld* simWorld() const { return world_.get(); }
    QString hubAddress() const;  // "127.0.0.1:PORT", empty before connectHub
    QString secretFile() const { return secretFile_; }

    // The tracker's own hub link (marker board, rover, fixes). False with lastError().
    bool connectHub(const QString& host, int port, const QString& secretFile);
    bool hubConnected() const;

    // Cameras: chosen, connected and disconnected at any time. Disconnecting a camera in
    // use stops tracking first. False with lastError() when it cannot be opened.
    bool connectCamera(Side side, const CameraChoice& choice);
    void disconnectCamera(Side side);
    bool cameraConnected(Side side) const { return cams_[index(side)].connected; }
    // A camera that failed (unplugged): the reason, until it is connected again.
    QString cameraProblem(Side side) const { return cams_[index(side)].problem; }
    CameraChoice cameraChoice(Side side) const { return cams_[index(side)].choice; }
    const Freshness& cameraFreshness(Side side) const { return *cams_[index(side)].fresh; }
    // The camera's lamp and whether its view is live. While the tracker holds the cameras
    // it reads them only at its steps: a camera is live then while its last read worked.
    SourceStatus cameraStatus(Side side) const;
    // The PTU's lamp: held by the tracker, the panel's state, or lost (red) while the panel
    // retries every second to get back a PTU that went away.
    SourceStatus ptuStatus() const;
    ViewState view(Side side) const;
    // The safe zone in the left image (centred), and the image size.
    cv::Rect safeZone() const;

    // Tracking: `p` in the window. Tracks at the current position, stop after stop, until
    // stopped. False with lastError() when something it needs is missing.
    bool startTracking();
    // Sim mode: drives the rover along `route`, tracking at each stop, with the same
    // mission::RouteRunner as `rosa mission` (its steps show in steps()). False with
    // lastError().
    bool driveRoute(const mission::Route& route, double speedMmS = 150);
    // Ends the loop at its next step (and stops the rover's drive); the PTU goes back to
    // the PtuController.
    void stopTracking();
    // The operator takes the PTU: tracking stops at its next step, the panel gets the port.
    void takeOverPtu() { stopTracking(); }
    // Esc: tracking stops, the rover stops, and the PTU halts (at once by hand; while the
    // tracker holds it, as soon as its current command returns).
    void haltEverything();
    Phase phase() const { return phase_; }
    static QString phaseText(Phase phase);
    // The tracking loop's steps in words ("background pair", "middle LED lit",
    // "following: pan -3.2, tilt 0.0", "fix"), the newest last (at most 200).
    QStringList steps() const { return steps_; }
    QString currentStep() const { return steps_.isEmpty() ? QString() : steps_.back(); }
    int followStepsTaken() const { return followSteps_; }
    int stopsTracked() const { return stopsTracked_; }
    // The last refusal or failure in words ("pan -172.0 deg is beyond the limit ...",
    // "the middle LED was not found ...", "left camera lost: ..."), empty when none.
    QString lastProblem() const { return lastProblem_; }
    QString lastError() const { return lastError_; }

    const QVector<FixRow>& fixes() const { return fixes_; }
    // The rover's odometry (its status reports, site frame, a point every 50 mm), oldest
    // first.
    const QVector<Pose2d>& odometry() const { return odometry_; }
    // The PTU's pan as last known (tracker or PtuController); ptuMoved() when it changes.
    double panDeg() const;
    int fixesPublished() const { return published_; }

    // Writes fixes.csv, fixes.json and stops/stop-NN/ (each capture set) into a new folder
    // `parent`/led-tracker-YYYYMMDD-HHMMSS[-N]; never into an existing non-empty one.
    // Returns the folder; empty with lastError() on failure. Blocks: the window uses
    // startExport.
    QString exportTo(const QString& parent);
    // Same, into exactly `folder` (must not exist or be empty).
    bool exportInto(const QString& folder);
    // The same export as a background job (its own thread, never the GUI's or the
    // tracker's): returns the folder it writes at once, exportProgress() after each file,
    // exportFinished() at the end. Empty with lastError() when refused (one at a time).
    QString startExport(const QString& parent);
    bool exporting() const { return exporting_; }

    // Consecutive stops that fail (not the LED lost from view once) before tracking stops.
    static constexpr int kMaxFailedStops = 3;

  signals:
    void phaseChanged(rosa::led_tracker_control::LedTrackerController::Phase phase);
    void stepChanged(const QString& step);
    void frameChanged(rosa::led_tracker_control::Side side);
    void camerasChanged();  // connected, disconnected, lost
    void fixAdded(int row);
    void odometryChanged();
    void problem(const QString& message);  // a refusal or failure the operator should read
    void hubChanged(bool connected);
    void ptuMoved();  // panDeg() changed
    void exportProgress(int done, int total);
    void exportFinished(const QString& folder, const QString& error);  // error empty: done

  private:
    struct Cam;
    struct Job;
    static int index(Side side) { return static_cast<int>(side); }
    void post(std::function<void()> job);
    void onUi(std::function<void()> fn);
    void workerLoop();
    void setPhase(Phase phase);
    void addStep(const QString& step);
    void report(const QString& message);
    void preview();
    bool readyToTrack();
    // Hands the PTU port to the tracker (on the worker); returns the port path.
    QString takePtuFromPanel();
    void givePtuToPanel();
    // On the worker, for each stop the route runner finished (tracked, fix published): the
    // views' overlays, the fix rows, the capture set for the export, a failure reported.
    void showStop(const mission::StopOutcome& outcome);
    void runLoop(std::optional<mission::Route> route, double speedMmS);
    void cameraLost(int side, const QString& why);
    void updateView(int side, const cv::Mat& image, TimePoint at);
    void showRecord(const tracking::StopRecord& record);
    std::vector<cv::Point2d> epipolarLine(cv::Point2d left) const;
    void pollOdometry();  // the rover's newest status report, on this thread
    // The overlays of the last fix are true of the PTU's pose then: cleared once it turned.
    void checkOverlays(double panDeg, double tiltDeg);
    void retryPtu();  // the panel's PTU gone after the hand-back: connect again
    // A new folder name under `parent` for an export; empty with lastError_.
    QString newExportFolder(const QString& parent);

    Clock* clock_;
    calib::Calibration calibration_;
    bool hasCalibration_ = false;
    QString calibrationFile_;
    tracking::TrackerSettings settings_;
    std::unique_ptr<mission::SimWorld> world_;
    std::unique_ptr<ptu::PtuController> ptu_;
    std::unique_ptr<marker_control::MarkerController> marker_;
    std::unique_ptr<hub::Client> hub_;      // the worker's (marker, rover, fixes)
    std::unique_ptr<hub::Client> stopHub_;  // the GUI thread's: the rover's stop only
    QString hubHost_;
    int hubPort_ = 0;
    QString secretFile_;

    struct Cam {
        CameraChoice choice;
        bool connected = false;
        QString problem;
        std::shared_ptr<camera::FrameSource> source;  // used on the worker only
        std::unique_ptr<Freshness> fresh;
        ViewState view;  // guarded by viewMutex_
    };
    Cam cams_[2];
    mutable std::mutex viewMutex_;

    Phase phase_ = Phase::Idle;
    std::atomic<bool> cancel_{false};
    std::atomic<bool> haltWanted_{false};
    std::atomic<bool> loopRunning_{false};
    QString ptuPort_;    // the port the tracker holds while tracking
    QString ptuWanted_;  // the port the panel must get back (retried while it fails)
    QTimer ptuRetryTimer_;
    std::atomic<double> trackerPan_{0};
    QStringList steps_;
    int followSteps_ = 0;
    int stopsTracked_ = 0;
    int published_ = 0;
    QString lastProblem_, lastError_;
    QVector<FixRow> fixes_;
    QVector<Pose2d> odometry_;
    std::vector<std::shared_ptr<const capture::CaptureSet>> captureSets_;  // per stop
    int failedInARow_ = 0;
    // The overlays' PTU pose (the fix's), guarded by viewMutex_.
    std::optional<std::pair<double, double>> overlayPose_;
    std::atomic<bool> exporting_{false};
    std::atomic<bool> exportCancel_{false};  // the controller is going away
    std::thread exportThread_;
    QTimer previewTimer_;
    QTimer odometryTimer_;
    std::atomic<bool> previewPending_{false};
    std::shared_ptr<RecordedBoard> replayBoard_;  // the board a recorded run saw

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<std::function<void()>> jobs_;
    bool stopping_ = false;
    std::thread worker_;
};

}  // namespace rosa::led_tracker_control
