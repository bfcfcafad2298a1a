#pragma once
// ROSA Vision's logic (thesis Figure 43), QtCore only: the window is a view over this
// object and tests drive it without one. Connect joins the hub; Start asks rosad's camera
// module for frames (CameraCommand/Start) and Stop turns the camera off; every frame that
// comes (CameraImage/Frame) updates the figures (frame rate, latency, dropped frames),
// the link lamp and, with Store Image on, is written to <folder>/<base><n>.jpg
// (rosa::camera_client::ImageStore: numbers continue, nothing is overwritten; a failure is shown
// and receiving goes on). Settings are remembered in QSettings.

#include <QObject>
#include <QSettings>
#include <QString>
#include <QTimer>

#include <deque>
#include <functional>
#include <memory>
#include <optional>

#include "rosa/camera_client/camera_client.h"
#include "rosa/camera_client/image_store.h"
#include "rosa/core/clock.h"
#include "rosa/hub/client.h"

namespace rosa::hub_qt {
class QtClient;
}

namespace rosa::vision {

using camera_client::CameraFrame;
using camera_client::CameraStatus;
using camera_client::ImageStore;

// The link lamp.
enum class Lamp {
    Off,      // not connected to the hub
    Waiting,  // connected; not receiving, or no frame yet
    Live,     // frames arrive
    Stale,    // receiving, but no frame for staleAfter()
    Lost,     // the hub link is down; the client is reconnecting
};
const char* toString(Lamp lamp);

class VisionController : public QObject {
    Q_OBJECT
  public:
    // `settings` (may be null: QSettings("ROSA", "ROSA Vision")) keeps the fields below.
    explicit VisionController(QObject* parent = nullptr, QSettings* settings = nullptr,
                              Clock& clock = SteadyClock::instance());
    ~VisionController() override;

    // Settings (remembered): the hub, the secret file, rosad's name, the stream, storing.
    QString hubHost() const { return hubHost_; }
    void setHubHost(const QString& v) {
        hubHost_ = v;
        save();
    }
    int hubPort() const { return hubPort_; }
    void setHubPort(int v) {
        hubPort_ = v;
        save();
    }
    QString secretFile() const { return secretFile_; }
    void setSecretFile(const QString& v) {
        secretFile_ = v;
        save();
    }
    QString rover() const { return rover_; }
    void setRover(const QString& v) {
        rover_ = v;
        save();
    }
    QString moduleName() const { return moduleName_; }
    void setModuleName(const QString& v) {
        moduleName_ = v;
        save();
    }
    double rateHz() const { return rateHz_; }
    void setRateHz(double v) {
        rateHz_ = v;
        save();
    }
    QString imageBase() const { return imageBase_; }
    void setImageBase(const QString& v);
    QString storeFolder() const { return storeFolder_; }
    void setStoreFolder(const QString& v);
    bool storeImages() const { return storeImages_; }
    void setStoreImages(bool on);
    bool show() const { return show_; }
    void setShow(bool on) {
        show_ = on;
        save();
        emit frameChanged();
    }

    // Joins the hub. False with lastError() when it cannot; nothing stays half open.
    bool connectHub();
    void disconnectHub();
    bool isConnected() const { return client_ != nullptr; }
    // Asks rosad for frames at rateHz(); false with lastError() when rosad cannot be reached.
    bool startReceiving();
    // Turns the rover's camera off (for every viewer: there is one camera).
    void stopReceiving();
    bool receiving() const { return receiving_; }

    Lamp lamp() const { return lamp_; }
    // The last frame received (its JPEG, capture time and pose).
    const std::optional<CameraFrame>& lastFrame() const { return lastFrame_; }
    std::uint64_t framesReceived() const { return stats().framesReceived; }
    // Frames the camera sent that never came (gaps in the sequence), since Start.
    std::uint64_t droppedFrames() const { return stats().dropped; }
    // Over the last two seconds of frames; 0 unless the lamp is Live (a stale stream, a
    // lost hub or a stopped camera has no rate now, whatever it had before).
    double framesPerSecond() const;
    // The last frame's age (on the clock) whenever the lamp is not Live: the picture shown
    // is then an old one, and the window greys it with this age. Empty while Live or
    // before the first frame.
    std::optional<Duration> frameStaleAge() const;
    // While receiving, a camera that reports itself "off" with its counts back at 0 (a
    // rosad that restarted) is asked for frames again, at most this often: the stream
    // resumes without Stop and Start.
    Duration restartEvery() const;
    // Starts asked again without the operator (since Connect).
    std::uint64_t restartsAsked() const { return restarts_; }
    // The last frame's age when it came: the rover's capture time to now (wall clocks).
    std::optional<double> latencyMs() const { return stats().latencyMs; }
    std::uint64_t framesStored() const { return stored_; }
    QString lastStoredPath() const { return lastStored_; }
    // Why the last frame was not stored (empty after a store that worked).
    QString storeError() const { return storeError_; }
    std::optional<CameraStatus> cameraStatus() const { return cameraStatus_; }
    QString lastError() const { return lastError_; }
    // No frame for this long while receiving: the lamp turns to Stale.
    Duration staleAfter() const;

  public slots:
    // Re-evaluates the lamp (a timer calls it four times a second; tests may too).
    void checkLink();

  signals:
    void connectionChanged(bool connected);
    void receivingChanged(bool receiving);
    void frameChanged();  // a new frame, or Show toggled
    void statsChanged();  // figures, lamp, camera status, store result
    void errorOccurred(const QString& message);
    // The last error no longer holds (frames arrive again): a view clears it.
    void errorCleared();

  private:
    void onMessage(const hub::Message& message);
    void onLinkState(hub::LinkState state);
    void onFrame(CameraFrame frame);
    // Asks for frames again (no operator action), at most once per restartEvery().
    void askAgain(TimePoint now);
    void storeFrame(const CameraFrame& frame);
    void setLamp(Lamp lamp);
    // Runs one camera command; false, with the reason shown, when it fails.
    bool command(const std::function<void()>& send);
    const camera_client::StreamStats& stats() const {
        static const camera_client::StreamStats none;
        return camera_ ? camera_->stats() : none;
    }
    void save();
    void fail(const QString& message);

    QSettings* settings_;
    std::unique_ptr<QSettings> ownSettings_;
    Clock& clock_;
    QString hubHost_ = "127.0.0.1";
    int hubPort_ = 5600;
    QString secretFile_;
    QString rover_ = "rosad";
    QString moduleName_ = "rosa-vision";
    double rateHz_ = 15;
    QString imageBase_ = "image";
    QString storeFolder_;
    bool storeImages_ = false;
    bool show_ = true;

    std::unique_ptr<hub::Client> client_;
    std::unique_ptr<camera_client::CameraClient> camera_;
    std::unique_ptr<hub_qt::QtClient> qtClient_;
    bool receiving_ = false;
    bool linkUp_ = false;
    Lamp lamp_ = Lamp::Off;
    QTimer lampTimer_;
    std::optional<CameraFrame> lastFrame_;
    std::optional<TimePoint> lastFrameAt_;      // stale counts from here (or from Start)
    std::optional<TimePoint> lastFrameCameAt_;  // the frame shown came then
    std::optional<TimePoint> lastAskedAt_;      // Start was last sent then
    std::uint64_t restarts_ = 0;
    std::deque<TimePoint> recent_;
    std::unique_ptr<ImageStore> store_;
    std::uint64_t stored_ = 0;
    QString lastStored_;
    QString storeError_;
    std::optional<CameraStatus> cameraStatus_;
    QString lastError_;
};

}  // namespace rosa::vision
