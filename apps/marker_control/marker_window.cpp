#include "marker_window.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QStackedWidget>
#include <QVBoxLayout>

#include "rosa/core/freshness.h"
#include "rosa/serial/byte_stream.h"

namespace rosa::marker_control {

namespace {
QString title(Led led) {
    const QString name = QString::fromStdString(std::string(rosa::ledName(led)));
    return name.left(1).toUpper() + name.mid(1);
}
}  // namespace

MarkerWindow::MarkerWindow(MarkerController& controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
    setWindowTitle("Marker Control");
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(buildConnection());
    layout->addWidget(buildLeds());
    // The last failure, in a space kept for it (four lines: a lost board's reason with a
    // long port path takes three): texts wrap in it and the window neither grows nor jumps.
    error_ = new QLabel(this);
    error_->setObjectName("errorLabel");
    error_->setWordWrap(true);
    error_->setStyleSheet("color: #b00020;");
    error_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    error_->setFixedHeight(4 * error_->fontMetrics().lineSpacing() + 4);
    error_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(error_);
    layout->addStretch(1);
    // Esc turns every LED off from anywhere in the window.
    new app_widgets::StopKey(
        this, [this] { controller_.allOff(); }, this);

    connect(&controller_, &MarkerController::stateChanged, this, &MarkerWindow::showState);
    connect(&controller_, &MarkerController::connectionChanged, this, &MarkerWindow::showState);
    connect(&controller_, &MarkerController::errorOccurred, error_, &QLabel::setText);
    connect(&controller_, &MarkerController::errorCleared, error_, &QLabel::clear);
    showMode();
    showState();
}

QWidget* MarkerWindow::buildConnection() {
    auto* box = new QGroupBox("Connection", this);
    auto* layout = new QVBoxLayout(box);
    auto* modes = new QHBoxLayout;
    serialMode_ = new QRadioButton("Serial port", box);
    hubMode_ = new QRadioButton("Through the hub (rosad)", box);
    serialMode_->setChecked(controller_.mode() == MarkerController::Mode::Serial);
    hubMode_->setChecked(controller_.mode() == MarkerController::Mode::Hub);
    modes->addWidget(serialMode_);
    modes->addWidget(hubMode_);
    modes->addStretch(1);
    layout->addLayout(modes);

    pages_ = new QStackedWidget(box);
    auto* serialPage = new QWidget(pages_);
    auto* serialForm = new QFormLayout(serialPage);
    port_ = new QComboBox(serialPage);
    port_->setEditable(true);
    for (const serial::PortInfo& info : serial::listSerialPorts()) {
        port_->addItem(QString::fromStdString(info.path));
    }
    port_->setCurrentText(controller_.port());
    port_->setMinimumContentsLength(24);
    baud_ = new QComboBox(serialPage);
    for (int rate : {1200, 2400, 4800, 9600, 19200}) {
        baud_->addItem(QString::number(rate), rate);
    }
    baud_->setCurrentText(QString::number(controller_.baud()));
    serialForm->addRow("Port:", port_);
    serialForm->addRow("Baud rate:", baud_);
    pages_->addWidget(serialPage);

    auto* hubPage = new QWidget(pages_);
    auto* hubForm = new QFormLayout(hubPage);
    hubHost_ = new QLineEdit(controller_.hubHost(), hubPage);
    hubPort_ = new QSpinBox(hubPage);
    hubPort_->setRange(1, 65535);
    hubPort_->setValue(controller_.hubPort());
    auto* secretRow = new QHBoxLayout;
    secret_ = new QLineEdit(controller_.secretFile(), hubPage);
    secret_->setPlaceholderText("file with the deployment's hub secret");
    auto* browse = new QPushButton("Browse…", hubPage);
    secretRow->addWidget(secret_, 1);
    secretRow->addWidget(browse);
    target_ = new QLineEdit(controller_.target(), hubPage);
    target_->setPlaceholderText("empty: find it by its service");
    hubForm->addRow("Hub address:", hubHost_);
    hubForm->addRow("Hub port:", hubPort_);
    hubForm->addRow("Secret file:", secretRow);
    hubForm->addRow("Rover daemon:", target_);
    pages_->addWidget(hubPage);
    layout->addWidget(pages_);

    auto* actions = new QHBoxLayout;
    connect_ = new QPushButton("Connect", box);
    connect_->setDefault(true);
    lamp_ = new app_widgets::ConnectionLamp(box);
    status_ = new QLabel(box);
    status_->setObjectName("statusLabel");
    status_->setWordWrap(true);
    status_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    // The status has the box's whole width under the buttons and a fixed space of five
    // lines: a long reason (a lost board's, read or write error, takes four) wraps in it,
    // whole, and neither squeezes the port fields above nor moves anything.
    status_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    status_->setFixedHeight(5 * status_->fontMetrics().lineSpacing() + 4);
    actions->addWidget(connect_);
    actions->addWidget(lamp_);
    actions->addStretch(1);
    layout->addLayout(actions);
    layout->addWidget(status_);

    connect(serialMode_, &QRadioButton::toggled, this, &MarkerWindow::showMode);
    connect(connect_, &QPushButton::clicked, this, &MarkerWindow::toggleConnection);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Hub secret file");
        if (!path.isEmpty()) {
            secret_->setText(path);
        }
    });
    return box;
}

QWidget* MarkerWindow::buildLeds() {
    auto* box = new QGroupBox("LEDs", this);
    ledsBox_ = box;
    auto* grid = new QGridLayout(box);
    grid->addWidget(new QLabel("<b>LED</b>", box), 0, 0);
    grid->addWidget(new QLabel("<b>On</b>", box), 0, 1);
    grid->addWidget(new QLabel("<b>Brightness</b>", box), 0, 2, 1, 2);
    int row = 1;
    // Front first, as the LEDs sit on the rover seen from above, facing forward.
    for (Led led : {Led::Front, Led::Middle, Led::Rear}) {
        LedRow& widgets = rows_[static_cast<std::size_t>(led)];
        widgets.lamp = new QLabel(box);
        widgets.lamp->setFixedSize(18, 18);
        auto* name = new QHBoxLayout;
        name->addWidget(widgets.lamp);
        name->addWidget(new QLabel(title(led), box));
        name->addStretch(1);
        widgets.on = new QCheckBox(box);
        widgets.on->setToolTip("Turn the " + title(led).toLower() + " LED on or off");
        widgets.spin = new QSpinBox(box);
        widgets.spin->setRange(marker::kMinBrightness, marker::kMaxBrightness);
        widgets.slider = new QSlider(Qt::Horizontal, box);
        widgets.slider->setRange(marker::kMinBrightness, marker::kMaxBrightness);
        widgets.slider->setMinimumWidth(220);
        grid->addLayout(name, row, 0);
        grid->addWidget(widgets.on, row, 1);
        grid->addWidget(widgets.spin, row, 2);
        grid->addWidget(widgets.slider, row, 3);
        connect(widgets.on, &QCheckBox::clicked, this,
                [this, led](bool checked) { controller_.setLedOn(led, checked); });
        // Spin box and slider show the same level at once; the board is told the level.
        connect(widgets.spin, qOverload<int>(&QSpinBox::valueChanged), this,
                [this, led, &widgets](int level) {
                    const QSignalBlocker block(widgets.slider);
                    widgets.slider->setValue(level);
                    controller_.setBrightness(led, level);
                });
        connect(widgets.slider, &QSlider::valueChanged, this, [this, led, &widgets](int level) {
            const QSignalBlocker block(widgets.spin);
            widgets.spin->setValue(level);
            controller_.setBrightness(led, level);
        });
        ++row;
    }
    grid->setColumnStretch(3, 1);
    allOff_ = new QPushButton("All off  (Esc)", box);
    allOff_->setObjectName("allOffButton");
    allOff_->setToolTip("Turn every LED off; Esc does it from anywhere in the window");
    allOff_->setStyleSheet(
        "QPushButton { background: #c62828; color: white; font-weight: bold; "
        "padding: 6px 14px; border-radius: 4px; }"
        "QPushButton:disabled { background: #d9a0a0; }");
    allOff_->setFocusPolicy(Qt::NoFocus);
    connect(allOff_, &QPushButton::clicked, &controller_, &MarkerController::allOff);
    grid->addWidget(allOff_, row, 0, 1, 4, Qt::AlignLeft);
    // What the board does now that the operator may not expect (an LED on at level 0), in
    // a line kept for it.
    hint_ = new QLabel(box);
    hint_->setObjectName("hintLabel");
    hint_->setWordWrap(true);
    hint_->setStyleSheet("color: #8a5a00;");
    hint_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    hint_->setFixedHeight(2 * hint_->fontMetrics().lineSpacing() + 4);
    hint_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    grid->addWidget(hint_, row + 1, 0, 1, 4);
    return box;
}

void MarkerWindow::showMode() {
    const int shown = serialMode_->isChecked() ? 0 : 1;
    // A stacked widget is as tall as its tallest page: let only the shown page count.
    for (int i = 0; i < pages_->count(); ++i) {
        pages_->widget(i)->setSizePolicy(
            QSizePolicy::Preferred, i == shown ? QSizePolicy::Preferred : QSizePolicy::Ignored);
    }
    pages_->setCurrentIndex(shown);
    // The fields keep their height whatever the texts below them say.
    pages_->setMinimumHeight(pages_->widget(shown)->sizeHint().height());
    pages_->adjustSize();
    adjustSize();
}

void MarkerWindow::toggleConnection() {
    if (controller_.isConnected()) {
        controller_.disconnectBoard();
        return;
    }
    error_->clear();
    controller_.setMode(serialMode_->isChecked() ? MarkerController::Mode::Serial
                                                 : MarkerController::Mode::Hub);
    controller_.setPort(port_->currentText().trimmed());
    controller_.setBaud(baud_->currentData().toInt());
    controller_.setHubHost(hubHost_->text().trimmed());
    controller_.setHubPort(hubPort_->value());
    controller_.setSecretFile(secret_->text().trimmed());
    controller_.setTarget(target_->text().trimmed());
    controller_.connectBoard();
}

void MarkerWindow::showState() {
    const bool connected = controller_.isConnected();
    connect_->setText(connected ? "Disconnect" : "Connect");
    serialMode_->setEnabled(!connected);
    hubMode_->setEnabled(!connected);
    pages_->setEnabled(!connected);
    // Only a board that answers can be driven, and only its fresh state is shown as live.
    const bool usable = controller_.responding();
    const std::optional<Duration> stale = controller_.staleAge();
    ledsBox_->setEnabled(usable);
    status_->setText(controller_.statusText());
    status_->setToolTip(controller_.statusText());
    hint_->setText(controller_.hint());
    using Lamp = app_widgets::ConnectionLamp::State;
    const Lamp lamp = !connected ? (controller_.lastError().isEmpty() ? Lamp::Off : Lamp::Alarm)
                      : usable   ? Lamp::Live
                      : stale || !controller_.boardProblem().isEmpty() ? Lamp::Alarm
                                                                       : Lamp::Waiting;
    lamp_->setState(lamp, controller_.statusText());
    status_->setStyleSheet(lamp == Lamp::Alarm && connected ? "color: #b00020; font-weight: bold;"
                                                            : QString());
    setWindowTitle("Marker Control — " + QString(!connected ? "not connected"
                                                 : usable   ? "connected"
                                                 : stale    ? "NOT RESPONDING"
                                                            : "board not reachable"));
    for (Led led : rosa::kAllLeds) {
        LedRow& widgets = rows_[static_cast<std::size_t>(led)];
        const LedState state = controller_.led(led);
        // While the operator's command is on its way (or the slider is in their hand) the
        // widgets keep their input; the board's reply sets them when it comes.
        if (!controller_.ledPending(led) && !widgets.slider->isSliderDown()) {
            const QSignalBlocker blockOn(widgets.on);
            widgets.on->setChecked(state.on);
            const QSignalBlocker blockSpin(widgets.spin);
            const QSignalBlocker blockSlider(widgets.slider);
            widgets.spin->setValue(state.brightness);
            widgets.slider->setValue(state.brightness);
        }
        // The lamp glows from dark grey to warm white with the light the LED gives.
        const int light = usable ? state.lightLevel() : 0;
        auto mix = [light](int dark, int lit) { return dark + (lit - dark) * light / 255; };
        widgets.lamp->setStyleSheet(
            QString("border-radius: 9px; border: 1px solid #555; background: rgb(%1,%2,%3);")
                .arg(mix(60, 255))
                .arg(mix(60, 244))
                .arg(mix(60, 170)));
        QString tip = state.on ? QString("on, brightness %1").arg(state.brightness)
                               : QString("off (brightness %1 remembered)").arg(state.brightness);
        if (state.on && state.brightness == 0)
            tip += QString(": no light at brightness 0");
        if (stale)
            tip = QString("last known %1 ago: %2")
                      .arg(QString::fromStdString(formatAge(*stale)), tip);
        widgets.lamp->setToolTip(tip);
        widgets.lamp->setProperty("stale", stale.has_value());
    }
}

}  // namespace rosa::marker_control
