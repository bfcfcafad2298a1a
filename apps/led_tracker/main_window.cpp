#include "main_window.h"

#include <algorithm>

#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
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
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QShortcut>
#include <QSpinBox>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QTime>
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
using led_tracker_control::SourceStatus;

namespace {

ConnectionLamp::State lampState(SourceStatus::Level level) {
    switch (level) {
        case SourceStatus::Level::Off:
            return ConnectionLamp::State::Off;
        case SourceStatus::Level::Waiting:
            return ConnectionLamp::State::Waiting;
        case SourceStatus::Level::Live:
            return ConnectionLamp::State::Live;
        case SourceStatus::Level::Alarm:
            return ConnectionLamp::State::Alarm;
    }
    return ConnectionLamp::State::Off;
}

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
    // The export runs in the background: its progress here, the window usable meanwhile.
    exportProgress_ = new QProgressBar;
    exportProgress_->setFormat(tr("export %v/%m"));
    exportProgress_->setMaximumWidth(140);
    exportProgress_->hide();
    exportLabel_ = new QLabel;
    bar->addWidget(trackButton_);
    bar->addWidget(stopButton_);
    bar->addWidget(haltButton_);
    bar->addSpacing(12);
    bar->addWidget(routeBox_);
    bar->addWidget(driveButton_);
    bar->addWidget(exportButton_);
    bar->addWidget(exportProgress_);
    bar->addWidget(exportLabel_);
    bar->addStretch();
    const char* lampNames[5] = {"Left", "Right", "PTU", "Marker", "Hub"};
    for (int i = 0; i < 5; ++i) {
        lamps_[i] = new ConnectionLamp;
        bar->addWidget(lamps_[i]);
        bar->addWidget(lampLabel(tr(lampNames[i])));
    }
    outer->addLayout(bar);

    // No calibration found: said at the top, with the way out, until one is loaded.
    calibBanner_ = new QFrame;
    calibBanner_->setObjectName("calibrationBanner");
    calibBanner_->setStyleSheet("#calibrationBanner{background:#fff3cd;border:1px solid #c9a227}");
    auto* bannerLayout = new QHBoxLayout(calibBanner_);
    bannerLayout->setContentsMargins(6, 3, 6, 3);
    calibBannerText_ = new QLabel;
    calibBannerText_->setWordWrap(true);
    auto* chooseCalib = new QPushButton(tr("Choose calibration…"));
    connect(chooseCalib, &QPushButton::clicked, this, &MainWindow::chooseCalibration);
    bannerLayout->addWidget(calibBannerText_, 1);
    bannerLayout->addWidget(chooseCalib);
    calibBanner_->hide();
    outer->addWidget(calibBanner_);

    // 1280 x 800: the two views and the tracking state on top; below them the site map and
    // the tabs (the fixes, the system configuration), wide enough for the PTU panel whole.
    auto* split = new QSplitter(Qt::Vertical);
    split->setObjectName("mainSplit");
    outer->addWidget(split, 1);
    auto* top = new QWidget;
    auto* topLayout = new QHBoxLayout(top);
    topLayout->setContentsMargins(0, 0, 0, 0);
    topLayout->addWidget(new CameraView(controller_, Side::Left), 1);
    topLayout->addWidget(new CameraView(controller_, Side::Right), 1);
    auto* state = new QGroupBox(tr("Tracking"));
    state->setFixedWidth(330);
    auto* stateLayout = new QVBoxLayout(state);
    phaseLabel_ = new QLabel;
    phaseLabel_->setStyleSheet("font-size:15px;font-weight:bold");
    stepLabel_ = new QLabel;
    stepLabel_->setWordWrap(true);
    countsLabel_ = new QLabel;
    problemLabel_ = new QLabel;
    problemLabel_->setWordWrap(true);
    problemLabel_->setStyleSheet("color:#b71c1c");
    stepsList_ = new QListWidget;
    for (QWidget* w :
         std::initializer_list<QWidget*>{phaseLabel_, stepLabel_, countsLabel_, problemLabel_})
        stateLayout->addWidget(w);
    stateLayout->addWidget(stepsList_, 1);
    topLayout->addWidget(state);
    split->addWidget(top);

    auto* lower = new QSplitter(Qt::Horizontal);
    lower->setObjectName("lowerSplit");
    lower->addWidget(new SiteMap(controller_));
    table_ = new QTableWidget(0, 12);
    table_->setObjectName("fixesTable");
    table_->setHorizontalHeaderLabels({tr("Time"), tr("Stop"), tr("LED"), tr("Cam X"), tr("Cam Y"),
                                       tr("Cam Z"), tr("Base X"), tr("Base Y"), tr("Base Z"),
                                       tr("Resid. px"), tr("Heading"), tr("Incl.")});
    table_->setToolTip(
        tr("Camera and base coordinates in mm; the residual in px; heading and "
           "inclination in degrees"));
    table_->verticalHeader()->hide();
    table_->verticalHeader()->setDefaultSectionSize(20);
    // Every column in view at 1280 x 800: the columns share the width (no horizontal
    // scrolling), each at least as wide as its widest number.
    table_->horizontalHeader()->setMinimumSectionSize(24);
    table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    table_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    auto* config = new QTabWidget;
    config->setObjectName("systemConfiguration");
    // Every tab in view: no scroll arrows hiding Settings.
    config->setUsesScrollButtons(false);
    config->addTab(table_, tr("Fixes"));
    auto* camTab = new QWidget;
    auto* camLayout = new QHBoxLayout(camTab);
    camLayout->addWidget(makeCameraGroup(Side::Left, cams_[0]));
    camLayout->addWidget(makeCameraGroup(Side::Right, cams_[1]));
    config->addTab(camTab, tr("Cameras"));
    // The PTU Control panel, usable by hand whenever the tracker does not hold the PTU.
    auto* ptuPanel = new ptu::PtuPanel(controller_->ptu());
    auto* ptuScroll = new QScrollArea;
    ptuScroll->setWidget(ptuPanel);
    ptuScroll->setWidgetResizable(true);
    ptuScroll->setFrameShape(QFrame::NoFrame);
    config->addTab(ptuScroll, tr("PTU"));
    config->addTab(makeMarkerTab(), tr("Marker"));
    config->addTab(makeHubTab(), tr("Hub"));
    config->addTab(makeSettingsTab(), tr("Settings"));
    // Never narrower than the PTU panel, so its Connect and its controls are in view.
    config->setMinimumWidth(ptuPanel->minimumSizeHint().width() + 8);
    lower->addWidget(config);
    lower->setStretchFactor(0, 2);
    lower->setStretchFactor(1, 5);
    lower->setCollapsible(0, false);
    lower->setCollapsible(1, false);
    split->addWidget(lower);
    split->setStretchFactor(0, 4);
    split->setStretchFactor(1, 5);
    split->setCollapsible(0, false);
    split->setCollapsible(1, false);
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
    connect(controller_, &LedTrackerController::exportProgress, this, [this](int done, int total) {
        exportProgress_->setMaximum(total);
        exportProgress_->setValue(done);
    });
    connect(controller_, &LedTrackerController::exportFinished, this,
            [this](const QString& folder, const QString& error) {
                exportProgress_->hide();
                exportButton_->setEnabled(true);
                exportLabel_->setText(error.isEmpty()
                                          ? tr("exported %1").arg(QDir(folder).dirName())
                                          : tr("export failed"));
                exportLabel_->setToolTip(error.isEmpty() ? folder : error);
                updateStatus();
            });
    auto* lampTimer = new QTimer(this);
    connect(lampTimer, &QTimer::timeout, this, &MainWindow::updateLamps);
    lampTimer->start(250);
    updateStatus();
    updateLamps();
    updateCalibration();

    if (settings_) {
        restoreGeometry(settings_->value("window/geometry").toByteArray());
        // (Keys of this layout; the side-panel layout's "window/split" no longer applies.)
        split->restoreState(settings_->value("window/split2").toByteArray());
        lower->restoreState(settings_->value("window/lower2").toByteArray());
        routeBox_->setCurrentText(settings_->value("route", "short").toString());
    }
}

QWidget* MainWindow::makeCameraGroup(Side side, CameraRow& row) {
    auto* box = new QGroupBox(side == Side::Left ? tr("Left camera") : tr("Right camera"));
    auto* form = new QFormLayout(box);
    row.kind = new QComboBox;
    row.kind->setObjectName(side == Side::Left ? "leftSource" : "rightSource");
    row.kind->addItem(tr("Linux device"), int(CameraChoice::Kind::Device));
    // The simulated world's cameras exist only with --sim.
    if (controller_->simWorld())
        row.kind->addItem(tr("Simulated lander camera"), int(CameraChoice::Kind::Simulated));
    row.kind->addItem(tr("Recorded run"), int(CameraChoice::Kind::Replay));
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
    const auto selectKind = [&row](CameraChoice::Kind kind) {
        const int at = row.kind->findData(int(kind));
        if (at >= 0)
            row.kind->setCurrentIndex(at);
    };
    if (settings_) {
        // Stored as 0 device, 1 simulated, 2 recorded run.
        const int stored = settings_->value("camera/" + key + "/kind", 0).toInt();
        selectKind(stored == 1   ? CameraChoice::Kind::Simulated
                   : stored == 2 ? CameraChoice::Kind::Replay
                                 : CameraChoice::Kind::Device);
        row.device->setValue(
            settings_->value("camera/" + key + "/device", side == Side::Left ? 0 : 1).toInt());
        row.folder->setText(settings_->value("camera/" + key + "/folder").toString());
    }
    if (controller_->cameraChoice(side).kind != CameraChoice::Kind::None)
        selectKind(controller_->cameraChoice(side).kind);
    connect(row.connect, &QPushButton::clicked, this, [this, side, &row] {
        if (controller_->cameraConnected(side)) {
            controller_->disconnectCamera(side);
            return;
        }
        CameraChoice c;
        c.kind = static_cast<CameraChoice::Kind>(row.kind->currentData().toInt());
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
    calibFile_ = new QLabel;
    calibFile_->setWordWrap(true);
    auto* chooseCalib = new QPushButton(tr("Choose…"));
    connect(chooseCalib, &QPushButton::clicked, this, &MainWindow::chooseCalibration);
    form->addRow(tr("Calibration"), calibFile_);
    form->addRow(QString(), chooseCalib);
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
    // The problem with the time it came: it stays true of then, not of now.
    const QString problem = controller_->lastProblem();
    if (problem != shownProblem_) {
        shownProblem_ = problem;
        shownProblemAt_ = QTime::currentTime().toString(QStringLiteral("HH:mm:ss"));
    }
    problemLabel_->setText(problem.isEmpty() ? QString()
                                             : tr("%1  %2").arg(shownProblemAt_, problem));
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
        const SourceStatus st = controller_->cameraStatus(side);
        lamps_[i]->setState(lampState(st.level), st.text);
        cams_[i].lamp->setState(lampState(st.level), st.text);
        cams_[i].connect->setText(controller_->cameraConnected(side) ? tr("Disconnect")
                                                                     : tr("Connect"));
    }
    const SourceStatus ptu = controller_->ptuStatus();
    lamps_[2]->setState(lampState(ptu.level), ptu.text);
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
    exportInto(parent);
}

void MainWindow::exportInto(const QString& parent) {
    exportParent_->setText(parent);
    const QString folder = controller_->startExport(parent);
    if (folder.isEmpty()) {
        exportLabel_->setText(tr("export refused"));
        exportLabel_->setToolTip(controller_->lastError());
        QMessageBox::warning(this, tr("Export"), controller_->lastError());
        return;
    }
    exportButton_->setEnabled(false);
    exportProgress_->setRange(0, 0);  // busy until the first file is written
    exportProgress_->show();
    exportLabel_->setText(tr("exporting %1").arg(QDir(folder).dirName()));
    exportLabel_->setToolTip(folder);
}

void MainWindow::setCalibrationProblem(const QString& message) {
    calibProblem_ = message;
    updateCalibration();
}

void MainWindow::chooseCalibration() {
    const QString file = QFileDialog::getOpenFileName(
        this, tr("The lander's calibration"), controller_->calibrationFile(),
        tr("Calibration (*.yaml *.yml);;All files (*)"));
    if (file.isEmpty())
        return;
    if (!controller_->loadCalibrationFile(file)) {
        calibProblem_ = controller_->lastError();
    } else {
        calibProblem_.clear();
        if (settings_)
            settings_->setValue("calibration/file", file);
    }
    updateCalibration();
    updateStatus();
}

void MainWindow::updateCalibration() {
    const bool ok = controller_->hasCalibration() && calibProblem_.isEmpty();
    calibBanner_->setVisible(!ok);
    calibBannerText_->setText(
        controller_->hasCalibration()
            ? calibProblem_
            : tr("No calibration loaded: tracking is refused until one is chosen. %1")
                  .arg(calibProblem_));
    calibFile_->setText(controller_->hasCalibration() ? controller_->calibrationFile()
                                                      : tr("none loaded"));
}

void MainWindow::saveSettings() {
    if (!settings_)
        return;
    settings_->setValue("window/geometry", saveGeometry());
    if (auto* split = findChild<QSplitter*>("mainSplit"))
        settings_->setValue("window/split2", split->saveState());
    if (auto* lower = findChild<QSplitter*>("lowerSplit"))
        settings_->setValue("window/lower2", lower->saveState());
    settings_->setValue("route", routeBox_->currentText());
    for (int i = 0; i < 2; ++i) {
        const QString key = i == 0 ? "left" : "right";
        const auto kind = static_cast<CameraChoice::Kind>(cams_[i].kind->currentData().toInt());
        settings_->setValue("camera/" + key + "/kind", kind == CameraChoice::Kind::Simulated ? 1
                                                       : kind == CameraChoice::Kind::Replay  ? 2
                                                                                             : 0);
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
