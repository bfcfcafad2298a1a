#include "rosa/ptu_widgets/ptu_panel.h"

#include <QComboBox>
#include <QDial>
#include <QDoubleSpinBox>
#include <QFontDatabase>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollBar>
#include <QSignalBlocker>
#include <QVBoxLayout>
#include <cmath>

#include "rosa/app_widgets/status_widgets.h"
#include "rosa/core/freshness.h"
#include "rosa/ptu_control/ptu_controller.h"

namespace rosa::ptu {

using State = PtuController::State;

namespace {
// What a target box takes as typed; the unit's range is checked by the controller.
constexpr double kTypedLimitDeg = 999.99;
}  // namespace

PtuPanel::PtuPanel(PtuController* controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
    // --- connection ---------------------------------------------------------------------
    auto* connectionGroup = new QGroupBox(tr("Connection"));
    portBox_ = new QComboBox;
    portBox_->setEditable(true);
    portBox_->setInsertPolicy(QComboBox::NoInsert);
    portBox_->setMinimumContentsLength(24);
    portBox_->setToolTip(
        tr("A serial port of this machine, or a typed path such as a simulator's link"));
    portBox_->lineEdit()->setPlaceholderText(tr("/dev/ttyUSB0 or a simulator link"));
    refreshButton_ = new QPushButton(tr("Refresh"));
    refreshButton_->setToolTip(tr("List the serial ports again"));
    connectButton_ = new QPushButton(tr("Connect"));
    connectButton_->setDefault(false);
    stateLamp_ = new app_widgets::ConnectionLamp;
    stateText_ = new QLabel;
    stateText_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    auto* portRow = new QHBoxLayout;
    portRow->addWidget(new QLabel(tr("Port:")));
    portRow->addWidget(portBox_, 1);
    portRow->addWidget(refreshButton_);
    portRow->addWidget(connectButton_);
    auto* stateRow = new QHBoxLayout;
    stateRow->addWidget(stateLamp_);
    stateRow->addWidget(stateText_, 1);
    auto* connectionLayout = new QVBoxLayout(connectionGroup);
    connectionLayout->addLayout(portRow);
    connectionLayout->addLayout(stateRow);

    // --- command window -----------------------------------------------------------------
    auto* commandGroup = new QGroupBox(tr("Command window"));
    log_ = new QPlainTextEdit;
    log_->setReadOnly(true);
    log_->setMaximumBlockCount(2000);
    log_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    log_->setMinimumWidth(380);
    commandEdit_ = new QLineEdit;
    commandEdit_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    commandEdit_->setPlaceholderText(tr("Controller command, e.g. PP, TP-300, PS1500, V"));
    sendButton_ = new QPushButton(tr("Send"));
    auto* sendRow = new QHBoxLayout;
    sendRow->addWidget(commandEdit_, 1);
    sendRow->addWidget(sendButton_);
    auto* commandLayout = new QVBoxLayout(commandGroup);
    commandLayout->addWidget(log_, 1);
    commandLayout->addLayout(sendRow);

    // --- pan and tilt -------------------------------------------------------------------
    panGroup_ =
        makeAxisGroup(tr("Pan"), panSpin_, panDial_, panReadback_, panMovingLabel_, panRangeLabel_);
    tiltGroup_ = makeAxisGroup(tr("Tilt (negative looks down)"), tiltSpin_, tiltDial_,
                               tiltReadback_, tiltMovingLabel_, tiltRangeLabel_);
    auto* unitGroup = new QGroupBox(tr("Unit (read from the controller)"));
    resolutionLabel_ = new QLabel;
    speedLabel_ = new QLabel;
    softLimitsLabel_ = new QLabel;
    firmwareLabel_ = new QLabel;
    firmwareLabel_->setWordWrap(true);
    auto* unitForm = new QFormLayout(unitGroup);
    unitForm->addRow(tr("Resolution:"), resolutionLabel_);
    unitForm->addRow(tr("Speed:"), speedLabel_);
    unitForm->addRow(tr("Soft limits:"), softLimitsLabel_);
    unitForm->addRow(tr("Firmware:"), firmwareLabel_);
    auto* axes = new QVBoxLayout;
    axes->addWidget(panGroup_);
    axes->addWidget(tiltGroup_);
    axes->addWidget(unitGroup);
    axes->addStretch(1);

    // The last failure, in a space always kept for it (two lines), so that nothing moves
    // when one appears.
    errorLabel_ = new QLabel;
    errorLabel_->setObjectName(QStringLiteral("errorLabel"));
    errorLabel_->setWordWrap(true);
    errorLabel_->setStyleSheet(QStringLiteral("color: #b00020; font-weight: bold;"));
    errorLabel_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    errorLabel_->setFixedHeight(2 * errorLabel_->fontMetrics().lineSpacing() + 4);
    errorLabel_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    errorLabel_->setTextInteractionFlags(Qt::TextSelectableByMouse);

    flushButton_ = new QPushButton(tr("Flush"));
    flushButton_->setToolTip(tr("Discard whatever waits in the serial input"));
    resetButton_ = new QPushButton(tr("Reset"));
    resetButton_->setToolTip(
        tr("Calibrate: both axes run to their stops and back home (tens of seconds)"));
    haltButton_ = new QPushButton(tr("HALT  (Esc)"));
    haltButton_->setObjectName(QStringLiteral("haltButton"));
    haltButton_->setToolTip(tr("Stop both axes now; Esc does it from anywhere in the window"));
    haltButton_->setMinimumSize(180, 44);
    haltButton_->setFocusPolicy(Qt::NoFocus);
    haltButton_->setStyleSheet(QStringLiteral(
        "QPushButton { background: #c62828; color: white; font-size: 16px; font-weight: bold; "
        "border-radius: 6px; } QPushButton:pressed { background: #8e0000; } "
        "QPushButton:disabled { background: #d9a0a0; }"));
    new app_widgets::StopKey(
        this, [this] { controller_->halt(); }, this);
    buttonRow_ = new QHBoxLayout;
    buttonRow_->addWidget(haltButton_);
    buttonRow_->addWidget(flushButton_);
    buttonRow_->addWidget(resetButton_);
    buttonRow_->addStretch(1);

    auto* left = new QVBoxLayout;
    left->addWidget(connectionGroup);
    left->addWidget(commandGroup, 1);
    auto* columns = new QHBoxLayout;
    columns->addLayout(left, 3);
    columns->addLayout(axes, 2);
    auto* root = new QVBoxLayout(this);
    root->addLayout(columns, 1);
    root->addWidget(errorLabel_);
    root->addLayout(buttonRow_);

    // --- wiring -------------------------------------------------------------------------
    connect(refreshButton_, &QPushButton::clicked, this, &PtuPanel::refreshPorts);
    connect(connectButton_, &QPushButton::clicked, this, [this] {
        if (controller_->state() == State::Disconnected) {
            clearError();
            controller_->connectTo(portBox_->currentText());
        } else {
            controller_->disconnectPtu();
        }
    });
    connect(sendButton_, &QPushButton::clicked, this, &PtuPanel::sendTypedCommand);
    connect(commandEdit_, &QLineEdit::returnPressed, this, &PtuPanel::sendTypedCommand);
    connect(flushButton_, &QPushButton::clicked, controller_, &PtuController::flush);
    connect(resetButton_, &QPushButton::clicked, controller_, &PtuController::reset);
    connect(haltButton_, &QPushButton::clicked, controller_, &PtuController::halt);

    // Spin box (0.01°) and dial (whole degrees) show the same target; a committed value moves.
    auto wireAxis = [this](QDoubleSpinBox* spin, QDial* dial, bool pan) {
        connect(spin, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
                [this, spin, dial, pan](double v) {
                    const QSignalBlocker block(dial);
                    dial->setValue(static_cast<int>(std::lround(v)));
                    clearError();
                    command(pan, v);
                    (void)spin;
                });
        auto fromDial = [this, spin, dial] {
            const QSignalBlocker block(spin);
            spin->setValue(dial->value());
            clearError();
        };
        connect(dial, &QDial::valueChanged, this, [this, dial, fromDial, pan](int v) {
            fromDial();
            if (!dial->isSliderDown())
                command(pan, v);
        });
        connect(dial, &QDial::sliderReleased, this,
                [this, dial, pan] { command(pan, dial->value()); });
    };
    wireAxis(panSpin_, panDial_, true);
    wireAxis(tiltSpin_, tiltDial_, false);

    connect(controller_, &PtuController::stateChanged, this, [this] {
        updateState();
        if (controller_->state() == State::Connected)
            clearError();
    });
    connect(controller_, &PtuController::freshnessChanged, this, &PtuPanel::updatePosition);
    connect(controller_, &PtuController::infoChanged, this, &PtuPanel::updateInfo);
    connect(controller_, &PtuController::positionChanged, this, &PtuPanel::updatePosition);
    connect(controller_, &PtuController::busyChanged, this, [this] { updateState(); });
    connect(controller_, &PtuController::errorOccurred, this, [this](const QString& message) {
        panCommanded_.deg.reset();  // a refused move: show the controller's target again
        tiltCommanded_.deg.reset();
        showError(message);
    });
    // After a halt the old target is no goal any more: show where the PTU stops, as soon as
    // the controller reads it back.
    connect(controller_, &PtuController::haltSent, this, [this] {
        panCommanded_.deg.reset();
        tiltCommanded_.deg.reset();
    });
    connect(controller_, &PtuController::logLine, this, [this](const QString& line) {
        log_->appendPlainText(line);
        log_->verticalScrollBar()->setValue(log_->verticalScrollBar()->maximum());
    });

    refreshPorts();
    const QString last = controller_->lastPort();
    if (!last.isEmpty())
        portBox_->setCurrentText(last);
    updateState();
    updateInfo();
    updatePosition();
}

QGroupBox* PtuPanel::makeAxisGroup(const QString& title, QDoubleSpinBox*& spin, QDial*& dial,
                                   QLabel*& readback, QLabel*& moving, QLabel*& range) {
    auto* group = new QGroupBox(title);
    spin = new QDoubleSpinBox;
    spin->setDecimals(2);
    spin->setSingleStep(0.01);
    spin->setSuffix(QStringLiteral(" °"));
    spin->setKeyboardTracking(false);  // move when the value is committed, not per keystroke
    spin->setAccelerated(true);
    spin->setMinimumWidth(110);
    spin->setAlignment(Qt::AlignRight);
    dial = new QDial;
    dial->setNotchesVisible(true);
    dial->setNotchTarget(10);
    dial->setWrapping(false);
    dial->setFixedSize(96, 96);
    readback = new QLabel;
    QFont big = readback->font();
    big.setPointSizeF(big.pointSizeF() * 1.4);
    big.setBold(true);
    readback->setFont(big);
    readback->setMinimumWidth(100);
    readback->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
    moving = new QLabel;
    moving->setMinimumWidth(70);
    moving->setStyleSheet(QStringLiteral("color: #a06000; font-weight: bold;"));
    auto* readbackRow = new QHBoxLayout;
    readbackRow->addWidget(readback, 1);
    readbackRow->addWidget(moving);
    range = new QLabel;
    auto* form = new QFormLayout;
    form->addRow(tr("Position:"), readbackRow);
    form->addRow(tr("Target:"), spin);
    form->addRow(tr("Range:"), range);
    auto* layout = new QHBoxLayout(group);
    layout->addWidget(dial);
    layout->addLayout(form, 1);
    return group;
}

void PtuPanel::refreshPorts() {
    const QString typed = portBox_->currentText();
    portBox_->clear();
    for (const auto& port : PtuController::availablePorts()) {
        portBox_->addItem(port.description.isEmpty() ? port.path
                                                     : port.path + QStringLiteral("  (") +
                                                           port.description + QStringLiteral(")"),
                          port.path);
    }
    portBox_->setCurrentText(typed);
}

void PtuPanel::updateState() {
    const State state = controller_->state();
    const bool connected = state == State::Connected;
    using Lamp = app_widgets::ConnectionLamp::State;
    Lamp lamp = Lamp::Off;
    switch (state) {
        case State::Disconnected:
            lamp = controller_->lastError().isEmpty() ? Lamp::Off : Lamp::Alarm;
            break;
        case State::Connecting:
            lamp = Lamp::Waiting;
            break;
        case State::Connected:
            lamp = Lamp::Live;
            break;
        case State::Lost:
            lamp = Lamp::Alarm;
            break;
    }
    QString text = PtuController::stateText(state);
    if (state != State::Disconnected)
        text += QStringLiteral(" — ") + controller_->portPath();
    if (connected && controller_->busy())
        text += tr("  (busy)");
    stateText_->setText(text);
    stateLamp_->setState(lamp, text);
    connectButton_->setText(state == State::Disconnected ? tr("Connect") : tr("Disconnect"));
    connectButton_->setEnabled(state != State::Connecting);
    portBox_->setEnabled(state == State::Disconnected);
    refreshButton_->setEnabled(state == State::Disconnected);
    for (QWidget* w :
         std::initializer_list<QWidget*>{commandEdit_, sendButton_, panGroup_, tiltGroup_,
                                         flushButton_, resetButton_, haltButton_}) {
        w->setEnabled(connected);
    }
}

void PtuPanel::updateInfo() {
    const PtuInfo info = controller_->info();
    const AngleRange pan = controller_->panRange();
    const AngleRange tilt = controller_->tiltRange();
    auto apply = [](QDoubleSpinBox* spin, QDial* dial, QLabel* label, AngleRange r) {
        const QSignalBlocker b1(spin);
        const QSignalBlocker b2(dial);
        // The box takes any number typed (a box held to the range would turn a typed 200
        // into 20.00 and move there); the controller refuses what is out of range, saying
        // so, and sends nothing. The dial only turns within the range.
        spin->setRange(-kTypedLimitDeg, kTypedLimitDeg);
        spin->setToolTip(QStringLiteral("Target, %1° … %2°; Enter moves")
                             .arg(r.min, 0, 'f', 2)
                             .arg(r.max, 0, 'f', 2));
        dial->setRange(static_cast<int>(std::ceil(r.min)), static_cast<int>(std::floor(r.max)));
        label->setText(QStringLiteral("%1° … %2°").arg(r.min, 0, 'f', 2).arg(r.max, 0, 'f', 2));
    };
    if (info.pan.arcsecPerPosition <= 0) {
        panRangeLabel_->setText(tr("unknown until connected"));
        tiltRangeLabel_->setText(tr("unknown until connected"));
        for (QLabel* l : {resolutionLabel_, speedLabel_, softLimitsLabel_, firmwareLabel_})
            l->setText(tr("—"));
        return;
    }
    apply(panSpin_, panDial_, panRangeLabel_, pan);
    apply(tiltSpin_, tiltDial_, tiltRangeLabel_, tilt);
    resolutionLabel_->setText(tr("pan %1″, tilt %2″ per position")
                                  .arg(info.pan.arcsecPerPosition, 0, 'f', 4)
                                  .arg(info.tilt.arcsecPerPosition, 0, 'f', 4));
    speedLabel_->setText(
        tr("pan %1 °/s, tilt %2 °/s")
            .arg(static_cast<double>(info.pan.speed) * info.pan.degreesPerPosition(), 0, 'f', 1)
            .arg(static_cast<double>(info.tilt.speed) * info.tilt.degreesPerPosition(), 0, 'f', 1));
    softLimitsLabel_->setText(info.softLimitsEnabled ? tr("enabled")
                                                     : tr("DISABLED — hardware stops only"));
    softLimitsLabel_->setStyleSheet(
        info.softLimitsEnabled ? QString() : QStringLiteral("color: #b00020; font-weight: bold;"));
    QString firmware = QString::fromStdString(info.firmware);
    firmwareLabel_->setText(firmware.section(QLatin1Char(','), 0, 0));
    firmwareLabel_->setToolTip(firmware);
}

void PtuPanel::updatePosition() {
    if (!controller_->positionFreshness().known()) {
        panReadback_->setText(tr("—"));
        tiltReadback_->setText(tr("—"));
        return;
    }
    // Greyed when no read-back came for longer than the poll's limit; its age takes the
    // place of "moving" (which is just as old).
    const std::optional<Duration> stale = controller_->positionStaleAge();
    const QString age =
        stale ? QStringLiteral("%1 old").arg(QString::fromStdString(formatAge(*stale))) : QString();
    auto show = [&](QLabel* readback, QLabel* moving, double deg, bool isMoving) {
        readback->setText(QStringLiteral("%1°").arg(deg, 0, 'f', 2));
        readback->setStyleSheet(stale ? QStringLiteral("color: #9a9a9a;") : QString());
        readback->setProperty("stale", stale.has_value());
        moving->setText(stale ? age : isMoving ? tr("moving") : QString());
        moving->setStyleSheet(stale ? QStringLiteral("color: #9a9a9a;")
                                    : QStringLiteral("color: #a06000; font-weight: bold;"));
    };
    show(panReadback_, panMovingLabel_, controller_->panDeg(), controller_->panMoving());
    show(tiltReadback_, tiltMovingLabel_, controller_->tiltDeg(), controller_->tiltMoving());
    // The target boxes show the controller's targets, except while the operator edits them.
    auto follow = [](QDoubleSpinBox* spin, QDial* dial, Commanded& commanded, double target,
                     double step) {
        // Kept while the operator is typing a value not yet committed, or holds the dial.
        const bool editing =
            spin->hasFocus() && spin->cleanText().trimmed() != spin->textFromValue(spin->value());
        if (editing || dial->isSliderDown())
            return;
        if (commanded.deg) {
            const bool arrived = std::abs(*commanded.deg - target) <= step;
            if (!arrived && commanded.since.elapsed() < 2000)
                return;
            commanded.deg.reset();
        }
        const QSignalBlocker b1(spin), b2(dial);
        spin->setValue(target);
        dial->setValue(static_cast<int>(std::lround(target)));
    };
    const PtuInfo info = controller_->info();
    follow(panSpin_, panDial_, panCommanded_, controller_->panTargetDeg(),
           info.pan.degreesPerPosition());
    follow(tiltSpin_, tiltDial_, tiltCommanded_, controller_->tiltTargetDeg(),
           info.tilt.degreesPerPosition());
}

void PtuPanel::command(bool pan, double deg) {
    Commanded& c = pan ? panCommanded_ : tiltCommanded_;
    c.deg = deg;
    c.since.start();
    pan ? controller_->movePan(deg) : controller_->moveTilt(deg);
}

void PtuPanel::sendTypedCommand() {
    const QString text = commandEdit_->text().trimmed();
    if (text.isEmpty())
        return;
    controller_->sendCommand(text);
    commandEdit_->clear();
}

void PtuPanel::showError(const QString& message) {
    errorLabel_->setText(message);
}

void PtuPanel::clearError() {
    errorLabel_->clear();
}

}  // namespace rosa::ptu
