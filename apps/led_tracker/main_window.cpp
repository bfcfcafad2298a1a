#include "main_window.h"

#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QShortcut>
#include <QSpinBox>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>

#include "rosa/app_widgets/status_widgets.h"
#include "rosa/marker_control/controller.h"
#include "rosa/mission/routes.h"
#include "rosa/ptu_control/ptu_controller.h"
#include "rosa/ptu_widgets/ptu_panel.h"
#include "views.h"

namespace rosa::led_tracker {

using app_widgets::ConnectionLamp;
using led_tracker_control::CameraChoice;
using Phase = LedTrackerController::Phase;

namespace {

QLabel* lampLabel(const QString& text) {
    auto* l = new QLabel(text);
    l->setContentsMargins(0, 0, 8, 0);
    return l;
}

}  // namespace

MainWindow::MainWindow(LedTrackerController* controller, QSettings* settings, QWidget* parent)
    : QMainWindow(parent), controller_(controller), settings_(settings) {
    setWindowTitle(tr("ROSA LED Tracker"));
    auto* central = new QWidget;
    auto* outer = new QVBoxLayout(central);
    outer->setContentsMargins(6, 6, 6, 6);
    outer->setSpacing(4);

    // The command row: tracking, its stop, the halt, the route, the export; the lamps.
    auto* bar = new QHBoxLayout;
    trackButton_ = new QPushButton(tr("Track (P)"));
    stopButton_ = new QPushButton(tr("STOP tracking (S)"));
    stopButton_->setStyleSheet(
        "QPushButton{background:#c62828;color:white;font-weight:bold;padding:4px 12px}"
        "QPushButton:disabled{background:#e0a0a0}");
    haltButton_ = new QPushButton(tr("HALT all (Esc)"));
    haltButton_->setStyleSheet(
        "QPushButton{background:#7f0000;color:white;font-weight:bold;padding:4px 12px}");
    routeBox_ = new QComboBox;
    for (const auto& name : mission::routeNames())
        routeBox_->addItem(QString::fromStdString(name));
    driveButton_ = new QPushButton(tr("Drive route"));
    driveButton_->setToolTip(
        tr("Simulation: drive the rover along the route, tracking at each stop"));
    exportButton_ = new QPushButton(tr("Export…"));
    bar->addWidget(trackButton_);
    bar->addWidget(stopButton_);
    bar->addWidget(haltButton_);
    bar->addSpacing(12);
    bar->addWidget(routeBox_);
    bar->addWidget(driveButton_);
    bar->addWidget(exportButton_);
    bar->addStretch();
    const char* lampNames[5] = {"Left", "Right", "PTU", "Marker", "Hub"};
    for (int i = 0; i < 5; ++i) {
        lamps_[i] = new ConnectionLamp;
        bar->addWidget(lamps_[i]);
        bar->addWidget(lampLabel(tr(lampNames[i])));
    }
    outer->addLayout(bar);

    auto* split = new QSplitter(Qt::Horizontal);
    split->setObjectName("mainSplit");
    outer->addWidget(split, 1);

    // Left: the two views over the map and the results.
    auto* work = new QWidget;
    auto* workLayout = new QVBoxLayout(work);
    workLayout->setContentsMargins(0, 0, 0, 0);
    auto* viewsRow = new QHBoxLayout;
    viewsRow->addWidget(new CameraView(controller_, Side::Left), 1);
    viewsRow->addWidget(new CameraView(controller_, Side::Right), 1);
    workLayout->addLayout(viewsRow, 5);
    auto* lower = new QSplitter(Qt::Horizontal);
    lower->setObjectName("lowerSplit");
    lower->addWidget(new SiteMap(controller_));
    table_ = new QTableWidget(0, 12);
    table_->setHorizontalHeaderLabels({tr("Time"), tr("Stop"), tr("LED"), tr("Cam X"), tr("Cam Y"),
                                       tr("Cam Z"), tr("Base X"), tr("Base Y"), tr("Base Z"),
                                       tr("Resid. px"), tr("Heading"), tr("Incl.")});
    table_->setToolTip(tr("Camera and base coordinates in mm; heading and inclination in degrees"));
    table_->verticalHeader()->hide();
    table_->verticalHeader()->setDefaultSectionSize(20);
    table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    lower->addWidget(table_);
    lower->setStretchFactor(0, 2);
    lower->setStretchFactor(1, 3);
    workLayout->addWidget(lower, 4);
    split->addWidget(work);

    // Right: the tracking state and the system configuration.
    auto* side = new QWidget;
    auto* sideLayout = new QVBoxLayout(side);
    sideLayout->setContentsMargins(0, 0, 0, 0);
    auto* state = new QGroupBox(tr("Tracking"));
    auto* stateLayout = new QVBoxLayout(state);
    phaseLabel_ = new QLabel;
    phaseLabel_->setStyleSheet("font-size:15px;font-weight:bold");
    stepLabel_ = new QLabel;
    countsLabel_ = new QLabel;
    problemLabel_ = new QLabel;
    problemLabel_->setWordWrap(true);
    problemLabel_->setStyleSheet("color:#b71c1c");
    stepsList_ = new QListWidget;
    stepsList_->setMaximumHeight(96);
    for (QWidget* w : std::initializer_list<QWidget*>{phaseLabel_, stepLabel_, countsLabel_,
                                                      problemLabel_, stepsList_})
        stateLayout->addWidget(w);
    sideLayout->addWidget(state);
    auto* config = new QTabWidget;
    config->setObjectName("systemConfiguration");
    auto* camTab = new QWidget;
    auto* camLayout = new QVBoxLayout(camTab);
    camLayout->addWidget(makeCameraGroup(Side::Left, cams_[0]));
    camLayout->addWidget(makeCameraGroup(Side::Right, cams_[1]));
    camLayout->addStretch();
    config->addTab(camTab, tr("Cameras"));
    // The PTU Control panel, usable by hand whenever the tracker does not hold the PTU.
    auto* ptuPanel = new ptu::PtuPanel(controller_->ptu());
    auto* ptuScroll = new QScrollArea;
    ptuScroll->setWidget(ptuPanel);
    ptuScroll->setWidgetResizable(true);
    ptuScroll->setFrameShape(QFrame::NoFrame);
    config->addTab(ptuScroll, tr("PTU"));
    config->addTab(makeMarkerTab(), tr("Marker board"));
    config->addTab(makeHubTab(), tr("Hub"));
    config->addTab(makeSettingsTab(), tr("Settings"));
    sideLayout->addWidget(config, 1);
    side->setMinimumWidth(340);
    side->setMaximumWidth(400);
    split->addWidget(side);
    split->setStretchFactor(0, 3);
    split->setStretchFactor(1, 1);
    setCentralWidget(central);

    connect(trackButton_, &QPushButton::clicked, this, [this] {
        if (!controller_->startTracking())
            updateStatus();
    });
    connect(stopButton_, &QPushButton::clicked, controller_, &LedTrackerController::stopTracking);
    connect(haltButton_, &QPushButton::clicked, controller_, &LedTrackerController::haltEverything);
    connect(driveButton_, &QPushButton::clicked, this, [this] {
        try {
            controller_->driveRoute(mission::routeByName(routeBox_->currentText().toStdString()));
        } catch (const std::exception& e) {
            QMessageBox::warning(this, tr("Drive route"), e.what());
        }
    });
    connect(exportButton_, &QPushButton::clicked, this, &MainWindow::exportResults);
    // P as in the thesis, S stops; Esc works from every widget (StopKey).
    auto* p = new QShortcut(QKeySequence(Qt::Key_P), this);
    p->setContext(Qt::WindowShortcut);
    connect(p, &QShortcut::activated, trackButton_, &QPushButton::click);
    auto* s = new QShortcut(QKeySequence(Qt::Key_S), this);
    s->setContext(Qt::WindowShortcut);
    connect(s, &QShortcut::activated, controller_, &LedTrackerController::stopTracking);
    stopKey_ = new app_widgets::StopKey(
        this, [this] { controller_->haltEverything(); }, this);

    connect(controller_, &LedTrackerController::fixAdded, this, &MainWindow::addFixRow);
    for (auto sig : {&LedTrackerController::stepChanged, &LedTrackerController::problem})
        connect(controller_, sig, this, &MainWindow::updateStatus);
    connect(controller_, &LedTrackerController::phaseChanged, this, &MainWindow::updateStatus);
    connect(controller_, &LedTrackerController::camerasChanged, this, &MainWindow::updateLamps);
    auto* lampTimer = new QTimer(this);
    connect(lampTimer, &QTimer::timeout, this, &MainWindow::updateLamps);
    lampTimer->start(250);
    updateStatus();
    updateLamps();

    if (settings_) {
        restoreGeometry(settings_->value("window/geometry").toByteArray());
        split->restoreState(settings_->value("window/split").toByteArray());
        lower->restoreState(settings_->value("window/lower").toByteArray());
        routeBox_->setCurrentText(settings_->value("route", "short").toString());
    }
}

QWidget* MainWindow::makeCameraGroup(Side side, CameraRow& row) {
    auto* box = new QGroupBox(side == Side::Left ? tr("Left camera") : tr("Right camera"));
    auto* form = new QFormLayout(box);
    row.kind = new QComboBox;
    row.kind->addItems({tr("Linux device"), tr("Simulated lander camera"), tr("Recorded run")});
    row.device = new QSpinBox;
    row.device->setRange(0, 63);
    row.device->setPrefix("/dev/video");
    row.folder = new QLineEdit;
    row.folder->setPlaceholderText(tr("capture set folder"));
    row.connect = new QPushButton(tr("Connect"));
    row.lamp = new ConnectionLamp;
    auto* buttons = new QHBoxLayout;
    buttons->addWidget(row.lamp);
    buttons->addWidget(row.connect);
    form->addRow(tr("Source"), row.kind);
    form->addRow(tr("Device id"), row.device);
    form->addRow(tr("Recording"), row.folder);
    form->addRow(buttons);
    const QString key = side == Side::Left ? "left" : "right";
    if (settings_) {
        row.kind->setCurrentIndex(settings_->value("camera/" + key + "/kind", 0).toInt());
        row.device->setValue(
            settings_->value("camera/" + key + "/device", side == Side::Left ? 0 : 1).toInt());
        row.folder->setText(settings_->value("camera/" + key + "/folder").toString());
    }
    if (controller_->cameraChoice(side).kind == CameraChoice::Kind::Simulated)
        row.kind->setCurrentIndex(1);
    connect(row.connect, &QPushButton::clicked, this, [this, side, &row] {
        if (controller_->cameraConnected(side)) {
            controller_->disconnectCamera(side);
            return;
        }
        CameraChoice c;
        c.kind = row.kind->currentIndex() == 0   ? CameraChoice::Kind::Device
                 : row.kind->currentIndex() == 1 ? CameraChoice::Kind::Simulated
                                                 : CameraChoice::Kind::Replay;
        c.deviceId = row.device->value();
        c.replayFolder = row.folder->text();
        if (!controller_->connectCamera(side, c))
            QMessageBox::warning(this, tr("Camera"), controller_->lastError());
    });
    return box;
}

QWidget* MainWindow::makeMarkerTab() {
    auto* tab = new QWidget;
    auto* layout = new QVBoxLayout(tab);
    auto* m = controller_->marker();
    markerStatus_ = new QLabel;
    markerStatus_->setWordWrap(true);
    layout->addWidget(
        new QLabel(tr("The marker board through the hub (as Marker Control). The "
                      "tracker drives it while tracking.")));
    layout->addWidget(markerStatus_);
    const char* names[3] = {"Rear", "Middle", "Front"};
    for (int i = 0; i < 3; ++i) {
        ledBoxes_[i] = new QCheckBox(tr(names[i]) + tr(" LED"));
        layout->addWidget(ledBoxes_[i]);
        connect(ledBoxes_[i], &QCheckBox::clicked, m,
                [m, i](bool on) { m->setLedOn(rosa::kAllLeds[static_cast<std::size_t>(i)], on); });
    }
    auto* off = new QPushButton(tr("All off"));
    connect(off, &QPushButton::clicked, m, &marker_control::MarkerController::allOff);
    layout->addWidget(off);
    auto* connectButton = new QPushButton(tr("Connect through the hub"));
    connect(connectButton, &QPushButton::clicked, this, [this, m] {
        m->setMode(marker_control::MarkerController::Mode::Hub);
        m->setHubHost(hubHost_->text());
        m->setHubPort(hubPort_->value());
        m->setSecretFile(hubSecret_->text());
        if (!m->connectBoard())
            QMessageBox::warning(this, tr("Marker board"), m->lastError());
    });
    layout->addWidget(connectButton);
    layout->addStretch();
    connect(m, &marker_control::MarkerController::stateChanged, this, &MainWindow::updateLamps);
    return tab;
}

QWidget* MainWindow::makeHubTab() {
    auto* tab = new QWidget;
    auto* form = new QFormLayout(tab);
    hubHost_ = new QLineEdit(settings_ ? settings_->value("hub/host", "127.0.0.1").toString()
                                       : QStringLiteral("127.0.0.1"));
    hubPort_ = new QSpinBox;
    hubPort_->setRange(1, 65535);
    hubPort_->setValue(settings_ ? settings_->value("hub/port", 5600).toInt() : 5600);
    hubSecret_ = new QLineEdit(settings_ ? settings_->value("hub/secret").toString() : QString());
    if (!controller_->hubAddress().isEmpty()) {  // --sim: the world's own hub
        hubHost_->setText(controller_->hubAddress().section(':', 0, 0));
        hubPort_->setValue(controller_->hubAddress().section(':', 1).toInt());
        hubSecret_->setText(controller_->secretFile());
    }
    auto* connectButton = new QPushButton(tr("Connect"));
    connect(connectButton, &QPushButton::clicked, this, [this] {
        if (!controller_->connectHub(hubHost_->text(), hubPort_->value(), hubSecret_->text()))
            QMessageBox::warning(this, tr("Hub"), controller_->lastError());
        updateLamps();
    });
    form->addRow(tr("Host"), hubHost_);
    form->addRow(tr("Port"), hubPort_);
    form->addRow(tr("Secret file"), hubSecret_);
    form->addRow(connectButton);
    return tab;
}

QWidget* MainWindow::makeSettingsTab() {
    auto* tab = new QWidget;
    auto* form = new QFormLayout(tab);
    auto settings = controller_->trackerSettings();
    if (settings_) {
        settings.follow.hfovDeg =
            settings_->value("tracking/hfov", settings.follow.hfovDeg).toDouble();
        settings.follow.vfovDeg =
            settings_->value("tracking/vfov", settings.follow.vfovDeg).toDouble();
        settings.follow.safeZone.width =
            settings_->value("tracking/zone_w", settings.follow.safeZone.width).toInt();
        settings.follow.safeZone.height =
            settings_->value("tracking/zone_h", settings.follow.safeZone.height).toInt();
        try {
            controller_->setTrackerSettings(settings);
        } catch (const std::exception&) {
            settings = controller_->trackerSettings();
        }
    }
    auto* hfov = new QDoubleSpinBox;
    auto* vfov = new QDoubleSpinBox;
    for (auto* s : {hfov, vfov}) {
        s->setRange(5, 120);
        s->setSuffix(" °");
    }
    hfov->setValue(settings.follow.hfovDeg);
    vfov->setValue(settings.follow.vfovDeg);
    auto* zoneW = new QSpinBox;
    auto* zoneH = new QSpinBox;
    zoneW->setRange(10, 640);
    zoneH->setRange(10, 480);
    zoneW->setValue(settings.follow.safeZone.width);
    zoneH->setValue(settings.follow.safeZone.height);
    auto* oneStep = new QCheckBox(tr("One follow step per stop (the thesis)"));
    oneStep->setChecked(settings.oneStepPerStop);
    exportParent_ =
        new QLineEdit(settings_ ? settings_->value("export/parent", QDir::homePath()).toString()
                                : QDir::homePath());
    form->addRow(tr("Field of view, horizontal"), hfov);
    form->addRow(tr("Field of view, vertical"), vfov);
    form->addRow(tr("Safe zone width (px)"), zoneW);
    form->addRow(tr("Safe zone height (px)"), zoneH);
    form->addRow(oneStep);
    form->addRow(tr("Export into"), exportParent_);
    const auto apply = [this, hfov, vfov, zoneW, zoneH, oneStep] {
        auto s = controller_->trackerSettings();
        s.follow.hfovDeg = hfov->value();
        s.follow.vfovDeg = vfov->value();
        s.follow.safeZone = {zoneW->value(), zoneH->value()};
        s.oneStepPerStop = oneStep->isChecked();
        try {
            controller_->setTrackerSettings(s);
        } catch (const std::exception& e) {
            QMessageBox::warning(this, tr("Settings"), e.what());
        }
    };
    for (auto* sb : {hfov, vfov})
        connect(sb, &QDoubleSpinBox::editingFinished, this, apply);
    for (auto* sb : {zoneW, zoneH})
        connect(sb, &QSpinBox::editingFinished, this, apply);
    connect(oneStep, &QCheckBox::toggled, this, apply);
    return tab;
}

void MainWindow::showConfigTab(const QString& title) {
    auto* tabs = findChild<QTabWidget*>("systemConfiguration");
    for (int i = 0; tabs && i < tabs->count(); ++i)
        if (tabs->tabText(i) == title)
            tabs->setCurrentIndex(i);
}

void MainWindow::selectRoute(const QString& name) {
    routeBox_->setCurrentText(name);
}

void MainWindow::addFixRow(int index) {
    const auto& f = controller_->fixes()[index];
    const int r = table_->rowCount();
    table_->insertRow(r);
    const auto num = [](double v, int d = 0) { return QString::number(v, 'f', d); };
    const QStringList cells{f.time,
                            QString::number(f.stop),
                            rosa::ledName(f.led),
                            num(f.cameraMm.x()),
                            num(f.cameraMm.y()),
                            num(f.cameraMm.z()),
                            num(f.baseMm.x()),
                            num(f.baseMm.y()),
                            num(f.baseMm.z()),
                            num(f.residualPx, 2),
                            f.headingDeg ? num(*f.headingDeg, 1) : QString(),
                            f.inclinationDeg ? num(*f.inclinationDeg, 1) : QString()};
    for (int c = 0; c < cells.size(); ++c) {
        auto* item = new QTableWidgetItem(cells[c]);
        if (c >= 3)
            item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
        if (f.saturated)
            item->setToolTip(tr("the blob saturated: centroid fitted to its rim"));
        table_->setItem(r, c, item);
    }
    table_->scrollToBottom();
}

void MainWindow::updateStatus() {
    const Phase phase = controller_->phase();
    phaseLabel_->setText(tr("State: %1").arg(LedTrackerController::phaseText(phase)));
    phaseLabel_->setStyleSheet(phase == Phase::Idle
                                   ? "font-size:15px;font-weight:bold;color:#444"
                                   : "font-size:15px;font-weight:bold;color:#1b5e20");
    stepLabel_->setText(tr("Step: %1").arg(controller_->currentStep()));
    countsLabel_->setText(tr("Stops: %1 · follow steps: %2 · fixes sent: %3")
                              .arg(controller_->stopsTracked())
                              .arg(controller_->followStepsTaken())
                              .arg(controller_->fixesPublished()));
    problemLabel_->setText(controller_->lastProblem());
    const QStringList steps = controller_->steps();
    stepsList_->clear();
    for (int i = std::max(0, int(steps.size()) - 40); i < steps.size(); ++i)
        stepsList_->addItem(steps[i]);
    stepsList_->scrollToBottom();
    const bool idle = phase == Phase::Idle;
    trackButton_->setEnabled(idle);
    driveButton_->setEnabled(idle && controller_->simWorld());
    stopButton_->setEnabled(!idle);
    for (auto* box : ledBoxes_)
        box->setEnabled(idle);
}

void MainWindow::updateLamps() {
    for (int i = 0; i < 2; ++i) {
        const Side side = static_cast<Side>(i);
        const auto& fresh = controller_->cameraFreshness(side);
        ConnectionLamp* lamp = lamps_[i];
        QString why;
        ConnectionLamp::State st = ConnectionLamp::State::Off;
        if (!controller_->cameraProblem(side).isEmpty()) {
            st = ConnectionLamp::State::Alarm;
            why = controller_->cameraProblem(side);
        } else if (controller_->cameraConnected(side)) {
            st = fresh.fresh() ? ConnectionLamp::State::Live : ConnectionLamp::State::Waiting;
            why = controller_->cameraChoice(side).text();
            if (fresh.stale() && fresh.age())
                why += tr(": no frame for %1 s").arg(toSeconds(*fresh.age()), 0, 'f', 1);
        }
        lamp->setState(st, why);
        cams_[i].lamp->setState(st, why);
        cams_[i].connect->setText(controller_->cameraConnected(side) ? tr("Disconnect")
                                                                     : tr("Connect"));
    }
    auto* ptu = controller_->ptu();
    const bool tracking = controller_->phase() != Phase::Idle;
    if (tracking)
        lamps_[2]->setState(ConnectionLamp::State::Live, tr("held by the tracker"));
    else if (ptu->state() == ptu::PtuController::State::Connected)
        lamps_[2]->setState(
            ptu->positionStaleAge() ? ConnectionLamp::State::Waiting : ConnectionLamp::State::Live,
            ptu->portPath());
    else if (ptu->state() == ptu::PtuController::State::Lost)
        lamps_[2]->setState(ConnectionLamp::State::Alarm, ptu->lastError());
    else
        lamps_[2]->setState(ptu->state() == ptu::PtuController::State::Connecting
                                ? ConnectionLamp::State::Waiting
                                : ConnectionLamp::State::Off,
                            ptu::PtuController::stateText(ptu->state()));
    auto* m = controller_->marker();
    lamps_[3]->setState(!m->isConnected() ? ConnectionLamp::State::Off
                        : m->responding() ? ConnectionLamp::State::Live
                                          : ConnectionLamp::State::Alarm,
                        m->statusText());
    app_widgets::showValue(markerStatus_, m->statusText(), m->staleAge());
    for (int i = 0; i < 3; ++i)
        if (!m->ledPending(rosa::kAllLeds[static_cast<std::size_t>(i)]))
            ledBoxes_[i]->setChecked(m->led(rosa::kAllLeds[static_cast<std::size_t>(i)]).on);
    lamps_[4]->setState(controller_->hubConnected()           ? ConnectionLamp::State::Live
                        : controller_->hubAddress().isEmpty() ? ConnectionLamp::State::Off
                                                              : ConnectionLamp::State::Alarm,
                        controller_->hubAddress());
}

void MainWindow::exportResults() {
    const QString parent = QFileDialog::getExistingDirectory(
        this, tr("Export into a new folder under"), exportParent_->text());
    if (parent.isEmpty())
        return;
    exportParent_->setText(parent);
    const QString folder = controller_->exportTo(parent);
    if (folder.isEmpty())
        QMessageBox::warning(this, tr("Export"), controller_->lastError());
    else
        QMessageBox::information(this, tr("Export"), tr("Written to %1").arg(folder));
}

void MainWindow::saveSettings() {
    if (!settings_)
        return;
    settings_->setValue("window/geometry", saveGeometry());
    if (auto* split = findChild<QSplitter*>("mainSplit"))
        settings_->setValue("window/split", split->saveState());
    if (auto* lower = findChild<QSplitter*>("lowerSplit"))
        settings_->setValue("window/lower", lower->saveState());
    settings_->setValue("route", routeBox_->currentText());
    for (int i = 0; i < 2; ++i) {
        const QString key = i == 0 ? "left" : "right";
        settings_->setValue("camera/" + key + "/kind", cams_[i].kind->currentIndex());
        settings_->setValue("camera/" + key + "/device", cams_[i].device->value());
        settings_->setValue("camera/" + key + "/folder", cams_[i].folder->text());
    }
    settings_->setValue("hub/host", hubHost_->text());
    settings_->setValue("hub/port", hubPort_->value());
    settings_->setValue("hub/secret", hubSecret_->text());
    const auto& s = controller_->trackerSettings();
    settings_->setValue("tracking/hfov", s.follow.hfovDeg);
    settings_->setValue("tracking/vfov", s.follow.vfovDeg);
    settings_->setValue("tracking/zone_w", s.follow.safeZone.width);
    settings_->setValue("tracking/zone_h", s.follow.safeZone.height);
    settings_->setValue("export/parent", exportParent_->text());
}

void MainWindow::closeEvent(QCloseEvent* event) {
    controller_->stopTracking();
    saveSettings();
    event->accept();
}

}  // namespace rosa::led_tracker
