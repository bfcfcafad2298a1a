#pragma once
// Marker Control's window (thesis Figures 27 and 36): a view over MarkerController.

#include <QWidget>

#include <array>

#include "rosa/app_widgets/status_widgets.h"
#include "rosa/marker_control/controller.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QRadioButton;
class QSlider;
class QSpinBox;
class QStackedWidget;

namespace rosa::marker_control {

class MarkerWindow : public QWidget {
    Q_OBJECT
  public:
    explicit MarkerWindow(MarkerController& controller, QWidget* parent = nullptr);

    // For tests: the widgets an operator uses.
    QRadioButton* serialMode() const { return serialMode_; }
    QRadioButton* hubMode() const { return hubMode_; }
    QComboBox* portBox() const { return port_; }
    QComboBox* baudBox() const { return baud_; }
    QLineEdit* hubHostEdit() const { return hubHost_; }
    QSpinBox* hubPortBox() const { return hubPort_; }
    QLineEdit* secretEdit() const { return secret_; }
    QPushButton* connectButton() const { return connect_; }
    QCheckBox* onBox(Led led) const { return rows_[static_cast<std::size_t>(led)].on; }
    QSpinBox* levelBox(Led led) const { return rows_[static_cast<std::size_t>(led)].spin; }
    QSlider* levelSlider(Led led) const { return rows_[static_cast<std::size_t>(led)].slider; }
    QLabel* statusLabel() const { return status_; }
    QLabel* errorLabel() const { return error_; }
    // A hint about the board's state (an LED on at brightness 0 gives no light).
    QLabel* hintLabel() const { return hint_; }
    QPushButton* allOffButton() const { return allOff_; }
    app_widgets::ConnectionLamp* lamp() const { return lamp_; }

  private:
    struct LedRow {
        QCheckBox* on = nullptr;
        QSpinBox* spin = nullptr;
        QSlider* slider = nullptr;
        QLabel* lamp = nullptr;
    };
    void toggleConnection();
    void showState();
    void showMode();
    QWidget* buildConnection();
    QWidget* buildLeds();

    MarkerController& controller_;
    QRadioButton* serialMode_ = nullptr;
    QRadioButton* hubMode_ = nullptr;
    QStackedWidget* pages_ = nullptr;
    QComboBox* port_ = nullptr;
    QComboBox* baud_ = nullptr;
    QLineEdit* hubHost_ = nullptr;
    QSpinBox* hubPort_ = nullptr;
    QLineEdit* secret_ = nullptr;
    QLineEdit* target_ = nullptr;
    QPushButton* connect_ = nullptr;
    QLabel* status_ = nullptr;
    QLabel* error_ = nullptr;
    QLabel* hint_ = nullptr;
    QPushButton* allOff_ = nullptr;
    app_widgets::ConnectionLamp* lamp_ = nullptr;
    QWidget* ledsBox_ = nullptr;
    std::array<LedRow, rosa::kLedCount> rows_{};
};

}  // namespace rosa::marker_control
