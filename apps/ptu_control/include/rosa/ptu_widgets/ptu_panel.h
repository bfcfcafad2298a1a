#pragma once
// The PTU part of PTU Control (thesis Figure 17) as a reusable widget: connection set-up,
// the command window, and the pan and tilt groups (spin box to 0.01°, dial in whole
// degrees, the position read back). A view over a PtuController; the LED Tracker embeds it.
// Esc halts the PTU from any widget of the panel's window (and its dialogs).

#include <QElapsedTimer>
#include <QWidget>
#include <optional>

class QComboBox;
class QDial;
class QDoubleSpinBox;
class QGroupBox;
class QHBoxLayout;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QPushButton;

namespace rosa::app_widgets {
class ConnectionLamp;
}

namespace rosa::ptu {

class PtuController;

class PtuPanel : public QWidget {
    Q_OBJECT
  public:
    // `controller` must outlive the panel.
    explicit PtuPanel(PtuController* controller, QWidget* parent = nullptr);

    // The row with Flush, Reset and Halt; an application adds its own buttons (Close).
    QHBoxLayout* buttonRow() const { return buttonRow_; }

    // Re-reads the machine's serial ports into the port box (keeps what is typed).
    void refreshPorts();

    // For tests and the embedding application.
    QComboBox* portBox() const { return portBox_; }
    QPushButton* connectButton() const { return connectButton_; }
    QLineEdit* commandEdit() const { return commandEdit_; }
    QPushButton* sendButton() const { return sendButton_; }
    QPlainTextEdit* commandLog() const { return log_; }
    QDoubleSpinBox* panSpin() const { return panSpin_; }
    QDoubleSpinBox* tiltSpin() const { return tiltSpin_; }
    QDial* panDial() const { return panDial_; }
    QDial* tiltDial() const { return tiltDial_; }
    QLabel* stateLabel() const { return stateText_; }
    QLabel* panReadback() const { return panReadback_; }
    QLabel* tiltReadback() const { return tiltReadback_; }
    // "moving", or the read-back's age when it is stale.
    QLabel* panNote() const { return panMovingLabel_; }
    QPushButton* flushButton() const { return flushButton_; }
    QPushButton* resetButton() const { return resetButton_; }
    QPushButton* haltButton() const { return haltButton_; }
    QLabel* errorLabel() const { return errorLabel_; }
    app_widgets::ConnectionLamp* lamp() const { return stateLamp_; }

  private:
    QGroupBox* makeAxisGroup(const QString& title, QDoubleSpinBox*& spin, QDial*& dial,
                             QLabel*& readback, QLabel*& moving, QLabel*& range);
    void updateState();
    void updateInfo();
    void updatePosition();
    void sendTypedCommand();
    void showError(const QString& message);
    void clearError();

    // A target the operator commanded, until the controller reports it (or 2 s passed):
    // until then the box is not reset to the controller's older target.
    struct Commanded {
        std::optional<double> deg;
        QElapsedTimer since;
    };
    void command(bool pan, double deg);

    PtuController* controller_;
    Commanded panCommanded_, tiltCommanded_;
    QComboBox* portBox_;
    QPushButton* refreshButton_;
    QPushButton* connectButton_;
    app_widgets::ConnectionLamp* stateLamp_;
    QLabel* stateText_;
    QPlainTextEdit* log_;
    QLineEdit* commandEdit_;
    QPushButton* sendButton_;
    QDoubleSpinBox* panSpin_ = nullptr;
    QDoubleSpinBox* tiltSpin_ = nullptr;
    QDial* panDial_ = nullptr;
    QDial* tiltDial_ = nullptr;
    QLabel* panReadback_ = nullptr;
    QLabel* tiltReadback_ = nullptr;
    QLabel* panMovingLabel_ = nullptr;
    QLabel* tiltMovingLabel_ = nullptr;
    QLabel* panRangeLabel_ = nullptr;
    QLabel* tiltRangeLabel_ = nullptr;
    QLabel* resolutionLabel_;
    QLabel* speedLabel_;
    QLabel* softLimitsLabel_;
    QLabel* firmwareLabel_;
    QLabel* errorLabel_;
    QGroupBox* panGroup_ = nullptr;
    QGroupBox* tiltGroup_ = nullptr;
    QPushButton* flushButton_;
    QPushButton* resetButton_;
    QPushButton* haltButton_;
    QHBoxLayout* buttonRow_;
};

}  // namespace rosa::ptu
