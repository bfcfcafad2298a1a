#pragma once
// The Ground Station window (thesis Figure 19/21): connect, link, start, STOP (button and
// Esc, which works from any of the app's windows), the seven drive modes, parameters,
// accelerations, status (Figure 25), map and log. A view over Controller.

#include <QMainWindow>

#include "dialogs.h"
#include "map_widget.h"
#include "rosa/app_widgets/status_widgets.h"
#include "rosa/ground_station_control/controller.h"

class QComboBox;
class QPlainTextEdit;
class QDoubleSpinBox;
class QCheckBox;
class QLabel;
class QPushButton;
class QStackedWidget;

namespace rosa::ground_station {

class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    explicit MainWindow(Controller& controller, QWidget* parent = nullptr);

    // The drive command the mode inputs describe (what Go sends).
    mobility::DriveCommand commandFromInputs() const;
    ParameterDialog* parameterDialog() { return parameterDialog_; }
    AccelerationDialog* accelerationDialog() { return accelerationDialog_; }
    MapWidget* map() { return map_; }
    app_widgets::ConnectionLamp* lamp() { return lamp_; }

  public slots:
    void showConnectDialog();
    void go();
    void stopNow();

  private:
    QWidget* buildModePages();
    void refreshStatus();
    void refreshButtons();
    void refreshTitle();
    QDoubleSpinBox* input(const char* name, double lo, double hi, double value,
                          const QString& suffix);

    Controller& controller_;
    ParameterDialog* parameterDialog_;
    AccelerationDialog* accelerationDialog_;
    MapWidget* map_;
    QPushButton *connectButton_, *linkButton_, *startButton_, *stopButton_, *goButton_,
        *parametersButton_, *accelerationsButton_;
    QComboBox* modeCombo_;
    QStackedWidget* pages_;
    QLabel *connectionLabel_, *stateLabel_, *xLabel_, *yLabel_, *headingLabel_, *leftLabel_,
        *rightLabel_, *speedLabel_, *sourceLabel_, *landerLabel_, *reasonLabel_;
    QPlainTextEdit* log_;
    app_widgets::ConnectionLamp* lamp_;
    // Mode inputs.
    QDoubleSpinBox *basicLeft_, *basicRight_, *straightSpeed_, *distanceSpeed_, *distanceDistance_,
        *turnRadius_, *turnOmega_, *angleRadius_, *angleOmega_, *angleAngle_, *arcX_, *arcY_,
        *arcSpeed_, *faceX_, *faceY_, *faceRadius_, *faceSpeed_, *faceOmega_;
    QCheckBox *faceMinRadius_, *faceTail_;
};

}  // namespace rosa::ground_station
