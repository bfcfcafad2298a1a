#pragma once
// The LED Tracker's window (thesis Figure 54): both camera views, the system configuration
// (cameras, the PTU Control panel, the marker board, the hub), the tracking state, the
// fixes table and the site map. A view over LedTrackerController; keys: P tracks, S stops
// tracking, Esc stops everything and halts the PTU.

#include <QMainWindow>
#include <QSettings>

#include "rosa/led_tracker_control/controller.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTableWidget;

namespace rosa::app_widgets {
class ConnectionLamp;
class StopKey;
}  // namespace rosa::app_widgets

namespace rosa::led_tracker {

using led_tracker_control::LedTrackerController;
using led_tracker_control::Side;

class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    MainWindow(LedTrackerController* controller, QSettings* settings, QWidget* parent = nullptr);
    void selectRoute(const QString& name);
    // Shows the system configuration tab titled `title` ("PTU", "Marker", ...).
    void showConfigTab(const QString& title);
    QPushButton* driveButton() const { return driveButton_; }
    QPushButton* trackButton() const { return trackButton_; }
    QPushButton* haltButton() const { return haltButton_; }
    QPushButton* exportButton() const { return exportButton_; }
    QProgressBar* exportProgress() const { return exportProgress_; }
    QTableWidget* fixesTable() const { return table_; }
    // Says why no calibration is loaded (and where it was looked for) until one is chosen.
    void setCalibrationProblem(const QString& message);
    QWidget* calibrationBanner() const { return calibBanner_; }
    // Export into a new folder under `parent` in the background (Export… asks for it).
    void exportInto(const QString& parent);

  protected:
    void closeEvent(QCloseEvent* event) override;

  private:
    struct CameraRow {
        QComboBox* kind;
        QSpinBox* device;
        QLineEdit* folder;
        QPushButton* connect;
        app_widgets::ConnectionLamp* lamp;
    };
    QWidget* makeCameraGroup(Side side, CameraRow& row);
    QWidget* makeMarkerTab();
    QWidget* makeHubTab();
    QWidget* makeSettingsTab();
    void addFixRow(int index);
    void updateStatus();
    void updateLamps();
    void exportResults();
    void saveSettings();
    void chooseCalibration();
    void updateCalibration();

    LedTrackerController* controller_;
    QSettings* settings_;
    CameraRow cams_[2];
    QPushButton* trackButton_;
    QPushButton* stopButton_;
    QPushButton* haltButton_;
    QPushButton* driveButton_;
    QPushButton* exportButton_;
    QComboBox* routeBox_;
    QLabel* phaseLabel_;
    QLabel* stepLabel_;
    QLabel* countsLabel_;
    QLabel* problemLabel_;
    QListWidget* stepsList_;
    QTableWidget* table_;
    app_widgets::ConnectionLamp* lamps_[5];  // left, right, PTU, marker, hub
    QLabel* markerStatus_;
    QCheckBox* ledBoxes_[3];
    QLineEdit* hubHost_;
    QSpinBox* hubPort_;
    QLineEdit* hubSecret_;
    QLineEdit* exportParent_;
    QProgressBar* exportProgress_;
    QLabel* exportLabel_;
    QWidget* calibBanner_;
    QLabel* calibBannerText_;
    QLabel* calibFile_;
    QString calibProblem_;
    QString shownProblem_, shownProblemAt_;
    app_widgets::StopKey* stopKey_;
};

}  // namespace rosa::led_tracker
