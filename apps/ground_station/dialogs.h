#pragma once
// The Ground Station's dialogs: connection (Figure 22), parameters (Figure 23) and
// accelerations (Figure 24), each with Restore / OK / Cancel where the thesis has them.

#include <QDialog>

#include "rosa/ground_station_control/controller.h"

class QLabel;
class QLineEdit;
class QSpinBox;
class QDoubleSpinBox;

namespace rosa::ground_station {

class ConnectDialog : public QDialog {
    Q_OBJECT
  public:
    explicit ConnectDialog(const ConnectionSettings& settings, QWidget* parent = nullptr);
    ConnectionSettings settings() const;

  private:
    QLineEdit* host_;
    QSpinBox* port_;
    QLineEdit* name_;
    QLineEdit* secret_;
    QLineEdit* rover_;
};

class ParameterDialog : public QDialog {
    Q_OBJECT
  public:
    explicit ParameterDialog(QWidget* parent = nullptr);
    void setParameters(const mobility::MobilityParameters& p);
    mobility::MobilityParameters parameters() const;
    void restoreDefaults();

  signals:
    void parametersChosen(const mobility::MobilityParameters& p);

  private:
    void tryAccept();
    QDoubleSpinBox *baseline_, *cmLeft_, *cmRight_, *slipLeft_, *slipRight_, *zeroAngle_,
        *infiniteRadius_, *minRadius_;
    QSpinBox* samples_;
    QLabel* error_;
};

class AccelerationDialog : public QDialog {
    Q_OBJECT
  public:
    explicit AccelerationDialog(QWidget* parent = nullptr);
    void setAccelerations(const mobility::AccelerationSettings& a);
    mobility::AccelerationSettings accelerations() const;
    void restoreDefaults();

  signals:
    void accelerationsChosen(const mobility::AccelerationSettings& a);

  private:
    QDoubleSpinBox *leftAccel_, *leftDecel_, *rightAccel_, *rightDecel_;
};

}  // namespace rosa::ground_station
