#pragma once
// ROSA Vision's window (thesis Figure 43): a view over rosa::vision::VisionController.

#include <QWidget>

#include "rosa/app_widgets/status_widgets.h"
#include "rosa/rosa_vision_control/controller.h"

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace rosa::vision {

class VisionWindow : public QWidget {
    Q_OBJECT
  public:
    explicit VisionWindow(VisionController& controller, QWidget* parent = nullptr);

    // For tests: what an operator uses and sees.
    QLineEdit* hubHostEdit() const { return hubHost_; }
    QSpinBox* hubPortBox() const { return hubPort_; }
    QLineEdit* secretEdit() const { return secret_; }
    QPushButton* connectButton() const { return connect_; }
    QPushButton* startButton() const { return start_; }
    QPushButton* stopButton() const { return stop_; }
    QPushButton* showButton() const { return show_; }
    QCheckBox* storeBox() const { return store_; }
    QLineEdit* baseEdit() const { return base_; }
    QLineEdit* folderEdit() const { return folder_; }
    QLabel* imageLabel() const { return image_; }
    QLabel* figuresLabel() const { return figures_; }
    QLabel* frameInfoLabel() const { return frameInfo_; }
    QLabel* cameraLabel() const { return camera_; }
    QLabel* storeLabel() const { return storeStatus_; }
    QLabel* errorLabel() const { return error_; }
    app_widgets::ConnectionLamp* lamp() const { return lamp_; }

  private:
    void toggleConnection();
    void showFrame();
    void showStats();
    void showButtons();
    void takeSettings();

    VisionController& controller_;
    QLineEdit* hubHost_ = nullptr;
    QSpinBox* hubPort_ = nullptr;
    QLineEdit* secret_ = nullptr;
    QPushButton* connect_ = nullptr;
    QDoubleSpinBox* rate_ = nullptr;
    QPushButton* start_ = nullptr;
    QPushButton* stop_ = nullptr;
    QPushButton* show_ = nullptr;
    QCheckBox* store_ = nullptr;
    QLineEdit* base_ = nullptr;
    QLineEdit* folder_ = nullptr;
    QLabel* image_ = nullptr;
    QLabel* figures_ = nullptr;
    QLabel* frameInfo_ = nullptr;
    QLabel* camera_ = nullptr;
    QLabel* storeStatus_ = nullptr;
    QLabel* error_ = nullptr;
    app_widgets::ConnectionLamp* lamp_ = nullptr;
};

}  // namespace rosa::vision
