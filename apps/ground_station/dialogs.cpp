#include "dialogs.h"

#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace rosa::ground_station {
namespace {

QDoubleSpinBox* spin(const char* name, double lo, double hi, int decimals, const QString& suffix) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setDecimals(decimals);
    s->setSuffix(suffix);
    s->setSingleStep(decimals >= 3 ? 0.01 : 1.0);
    s->setMinimumWidth(130);
    return s;
}

// Restore / OK / Cancel, as in Figure 23.
QDialogButtonBox* buttons(QDialog* dialog, QPushButton** restore) {
    auto* box = new QDialogButtonBox(QDialogButtonBox::RestoreDefaults | QDialogButtonBox::Ok |
                                     QDialogButtonBox::Cancel);
    *restore = box->button(QDialogButtonBox::RestoreDefaults);
    (*restore)->setText("Restore");
    (*restore)->setObjectName("restoreButton");
    box->button(QDialogButtonBox::Ok)->setObjectName("okButton");
    box->button(QDialogButtonBox::Cancel)->setObjectName("cancelButton");
    QObject::connect(box, &QDialogButtonBox::rejected, dialog, &QDialog::reject);
    return box;
}

}  // namespace

ConnectDialog::ConnectDialog(const ConnectionSettings& s, QWidget* parent) : QDialog(parent) {
    setWindowTitle("Connect to the hub");
    setObjectName("connectDialog");
    auto* form = new QFormLayout;
    host_ = new QLineEdit(s.host);
    host_->setObjectName("hostEdit");
    port_ = new QSpinBox;
    port_->setObjectName("portSpin");
    port_->setRange(1, 65535);
    port_->setValue(s.port);
    name_ = new QLineEdit(s.name);
    name_->setObjectName("nameEdit");
    secret_ = new QLineEdit(s.secretFile);
    secret_->setObjectName("secretEdit");
    auto* browse = new QPushButton("Browse…");
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, "Hub secret file");
        if (!f.isEmpty())
            secret_->setText(f);
    });
    auto* secretRow = new QHBoxLayout;
    secretRow->addWidget(secret_);
    secretRow->addWidget(browse);
    rover_ = new QLineEdit(s.rover);
    rover_->setObjectName("roverEdit");
    form->addRow("Hub address", host_);
    form->addRow("Port", port_);
    form->addRow("Module name", name_);
    form->addRow("Secret file", secretRow);
    form->addRow("Rover daemon", rover_);
    auto* box = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    box->button(QDialogButtonBox::Ok)->setText("Connect");
    box->button(QDialogButtonBox::Ok)->setObjectName("okButton");
    connect(box, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(box, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(box);
}

ConnectionSettings ConnectDialog::settings() const {
    ConnectionSettings s;
    s.host = host_->text().trimmed();
    s.port = static_cast<quint16>(port_->value());
    s.name = name_->text().trimmed();
    s.secretFile = secret_->text().trimmed();
    s.rover = rover_->text().trimmed();
    return s;
}

ParameterDialog::ParameterDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle("ROSA parameters");
    setObjectName("parameterDialog");
    baseline_ = spin("baseline", 1, 2000, 1, " mm");
    cmLeft_ = spin("cmLeft", 0, 2000, 1, " mm");
    cmRight_ = spin("cmRight", 0, 2000, 1, " mm");
    slipLeft_ = spin("slipLeft", 0, 0.99, 2, "");
    slipRight_ = spin("slipRight", 0, 0.99, 2, "");
    slipLeft_->setSingleStep(0.01);
    slipRight_->setSingleStep(0.01);
    zeroAngle_ = spin("zeroAngle", 0, 10, 2, " degree");
    zeroAngle_->setSingleStep(0.01);
    infiniteRadius_ = spin("infiniteRadius", 0, 0.01, 6, "");
    infiniteRadius_->setSingleStep(0.000001);
    minRadius_ = spin("minRadius", 0, 100000, 2, " mm");
    samples_ = new QSpinBox;
    samples_->setObjectName("samples");
    samples_->setRange(1, 1000);
    auto* form = new QFormLayout;
    form->addRow("Track baseline", baseline_);
    form->addRow("CM to left track distance", cmLeft_);
    form->addRow("CM to right track distance", cmRight_);
    form->addRow("Left track slip (0-1)", slipLeft_);
    form->addRow("Right track slip (0-1)", slipRight_);
    form->addRow("Zero angle tolerance", zeroAngle_);
    form->addRow("Infinite turn radius tolerance", infiniteRadius_);
    form->addRow("Minimum turn radius", minRadius_);
    form->addRow("Number of speed samples for the average speed", samples_);
    error_ = new QLabel;
    error_->setObjectName("errorLabel");
    error_->setStyleSheet("color: #b00000");
    error_->setWordWrap(true);
    QPushButton* restore = nullptr;
    auto* box = buttons(this, &restore);
    connect(restore, &QPushButton::clicked, this, &ParameterDialog::restoreDefaults);
    connect(box, &QDialogButtonBox::accepted, this, &ParameterDialog::tryAccept);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(error_);
    layout->addWidget(box);
    setParameters({});
}

void ParameterDialog::setParameters(const mobility::MobilityParameters& p) {
    baseline_->setValue(p.track_baseline_mm);
    cmLeft_->setValue(p.cm_to_left_track_mm);
    cmRight_->setValue(p.cm_to_right_track_mm);
    slipLeft_->setValue(p.left_slip);
    slipRight_->setValue(p.right_slip);
    zeroAngle_->setValue(p.zero_angle_tolerance_deg);
    infiniteRadius_->setValue(p.infinite_radius_tolerance);
    minRadius_->setValue(p.minimum_turn_radius_mm);
    samples_->setValue(p.speed_samples);
    error_->clear();
}

mobility::MobilityParameters ParameterDialog::parameters() const {
    mobility::MobilityParameters p;
    p.track_baseline_mm = baseline_->value();
    p.cm_to_left_track_mm = cmLeft_->value();
    p.cm_to_right_track_mm = cmRight_->value();
    p.left_slip = slipLeft_->value();
    p.right_slip = slipRight_->value();
    p.zero_angle_tolerance_deg = zeroAngle_->value();
    p.infinite_radius_tolerance = infiniteRadius_->value();
    p.minimum_turn_radius_mm = minRadius_->value();
    p.speed_samples = samples_->value();
    return p;
}

void ParameterDialog::restoreDefaults() {
    setParameters({});
}

void ParameterDialog::tryAccept() {
    const auto p = parameters();
    try {
        p.validate();
    } catch (const std::exception& e) {
        error_->setText(e.what());  // stay open: nothing is sent
        return;
    }
    emit parametersChosen(p);
    accept();
}

AccelerationDialog::AccelerationDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle("ROSA accelerations");
    setObjectName("accelerationDialog");
    const double max = mobility::AccelerationSettings::kMaximum_mm_s2;
    leftAccel_ = spin("leftAcceleration", 1, max, 0, " mm/s²");
    leftDecel_ = spin("leftDeceleration", 1, max, 0, " mm/s²");
    rightAccel_ = spin("rightAcceleration", 1, max, 0, " mm/s²");
    rightDecel_ = spin("rightDeceleration", 1, max, 0, " mm/s²");
    auto* form = new QFormLayout;
    form->addRow("Left track acceleration", leftAccel_);
    form->addRow("Left track deceleration", leftDecel_);
    form->addRow("Right track acceleration", rightAccel_);
    form->addRow("Right track deceleration", rightDecel_);
    auto* note = new QLabel("Every speed change ramps at these rates; stops use the deceleration.");
    note->setWordWrap(true);
    QPushButton* restore = nullptr;
    auto* box = buttons(this, &restore);
    connect(restore, &QPushButton::clicked, this, &AccelerationDialog::restoreDefaults);
    connect(box, &QDialogButtonBox::accepted, this, [this] {
        emit accelerationsChosen(accelerations());
        accept();
    });
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(note);
    layout->addWidget(box);
    setAccelerations({});
}

void AccelerationDialog::setAccelerations(const mobility::AccelerationSettings& a) {
    leftAccel_->setValue(a.left_acceleration_mm_s2);
    leftDecel_->setValue(a.left_deceleration_mm_s2);
    rightAccel_->setValue(a.right_acceleration_mm_s2);
    rightDecel_->setValue(a.right_deceleration_mm_s2);
}

mobility::AccelerationSettings AccelerationDialog::accelerations() const {
    mobility::AccelerationSettings a;
    a.left_acceleration_mm_s2 = leftAccel_->value();
    a.left_deceleration_mm_s2 = leftDecel_->value();
    a.right_acceleration_mm_s2 = rightAccel_->value();
    a.right_deceleration_mm_s2 = rightDecel_->value();
    return a;
}

void AccelerationDialog::restoreDefaults() {
    setAccelerations({});
}

}  // namespace rosa::ground_station
