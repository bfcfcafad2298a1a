#include "main_window.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QShortcut>
#include <QSplitter>
#include <QStackedWidget>
#include <QStatusBar>
#include <QTime>
#include <QVBoxLayout>

#include <cmath>

namespace rosa::ground_station {

using mobility::DriveCommand;
using mobility::DriveMode;

MainWindow::MainWindow(Controller& controller, QWidget* parent)
    : QMainWindow(parent), controller_(controller) {
    setWindowTitle("ROSA Ground Station");
    parameterDialog_ = new ParameterDialog(this);
    accelerationDialog_ = new AccelerationDialog(this);

    // Link: connect, link, start (Figure 21's order), and STOP.
    auto* linkBox = new QGroupBox("Link");
    connectButton_ = new QPushButton("Connect…");
    connectButton_->setObjectName("connectButton");
    linkButton_ = new QPushButton("Link to ROSA");
    linkButton_->setObjectName("linkButton");
    startButton_ = new QPushButton("Start");
    startButton_->setObjectName("startButton");
    connectionLabel_ = new QLabel("not connected");
    connectionLabel_->setObjectName("connectionLabel");
    connectionLabel_->setWordWrap(true);
    connectionLabel_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    lamp_ = new app_widgets::ConnectionLamp;
    auto* linkRow = new QHBoxLayout;
    linkRow->addWidget(connectButton_);
    linkRow->addWidget(linkButton_);
    linkRow->addWidget(startButton_);
    auto* lampRow = new QHBoxLayout;
    lampRow->addWidget(lamp_, 0, Qt::AlignTop);
    lampRow->addWidget(connectionLabel_, 1);
    auto* linkLayout = new QVBoxLayout(linkBox);
    linkLayout->addLayout(linkRow);
    linkLayout->addLayout(lampRow);

    stopButton_ = new QPushButton("STOP  (Esc)");
    stopButton_->setObjectName("stopButton");
    stopButton_->setMinimumHeight(48);
    stopButton_->setStyleSheet(
        "QPushButton { background: #c62828; color: white; font-size: 20px; font-weight: bold; "
        "border-radius: 6px; } QPushButton:pressed { background: #8e0000; }");
    stopButton_->setFocusPolicy(Qt::NoFocus);
    // Esc stops from any window of the application, dialogs and input fields included.
    new app_widgets::StopKey(
        nullptr, [this] { stopNow(); }, this);
    connect(stopButton_, &QPushButton::clicked, this, &MainWindow::stopNow);

    // Drive modes.
    auto* modeBox = new QGroupBox("Drive mode");
    modeCombo_ = new QComboBox;
    modeCombo_->setObjectName("modeCombo");
    modeCombo_->addItems({"1  Basic drive (track speeds)", "2  Drive straight",
                          "3  Drive straight a distance", "4  Turn around", "5  Turn a given angle",
                          "6  Go to a point along an arc", "7  Face point and go"});
    pages_ = static_cast<QStackedWidget*>(buildModePages());
    // The box is as tall as the mode shown, not as the tallest mode.
    auto showPage = [this](int index) {
        for (int i = 0; i < pages_->count(); ++i)
            pages_->widget(i)->setSizePolicy(
                QSizePolicy::Preferred, i == index ? QSizePolicy::Preferred : QSizePolicy::Ignored);
        pages_->setCurrentIndex(index);
    };
    connect(modeCombo_, qOverload<int>(&QComboBox::currentIndexChanged), this, showPage);
    showPage(0);
    goButton_ = new QPushButton("Go");
    goButton_->setObjectName("goButton");
    connect(goButton_, &QPushButton::clicked, this, &MainWindow::go);
    auto* modeLayout = new QVBoxLayout(modeBox);
    modeLayout->addWidget(modeCombo_);
    modeLayout->addWidget(pages_);
    modeLayout->addWidget(goButton_);
    auto* conventions = new QLabel(
        "+Y forward, origin at the CG. Radius > 0 turns right, < 0 left.\n"
        "Angular speed > 0 is counter-clockwise. Points are in the global frame.");
    conventions->setStyleSheet("color: #555");
    conventions->setWordWrap(true);
    modeLayout->addWidget(conventions);

    parametersButton_ = new QPushButton("Parameters…");
    parametersButton_->setObjectName("parametersButton");
    accelerationsButton_ = new QPushButton("Accelerations…");
    accelerationsButton_->setObjectName("accelerationsButton");
    auto* settingsRow = new QHBoxLayout;
    settingsRow->addWidget(parametersButton_);
    settingsRow->addWidget(accelerationsButton_);

    // Status (Figure 25).
    auto* statusBox = new QGroupBox("ROSA status");
    auto* grid = new QFormLayout(statusBox);
    auto label = [](const char* name) {
        auto* l = new QLabel("–");
        l->setObjectName(name);
        l->setTextInteractionFlags(Qt::TextSelectableByMouse);
        return l;
    };
    stateLabel_ = label("stateLabel");
    xLabel_ = label("xLabel");
    yLabel_ = label("yLabel");
    headingLabel_ = label("headingLabel");
    leftLabel_ = label("leftLabel");
    rightLabel_ = label("rightLabel");
    speedLabel_ = label("speedLabel");
    sourceLabel_ = label("sourceLabel");
    landerLabel_ = label("landerLabel");
    reasonLabel_ = label("reasonLabel");
    reasonLabel_->setWordWrap(true);
    stateLabel_->setWordWrap(true);
    // Spaces kept for the longest texts (a stale state, a rover back somewhere else): the
    // box never grows, so the map above never shrinks when a message appears.
    for (auto [l, lines] : {std::pair{stateLabel_, 2}, std::pair{reasonLabel_, 3}}) {
        l->setAlignment(Qt::AlignLeft | Qt::AlignTop);
        l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
        l->setFixedHeight(lines * l->fontMetrics().lineSpacing() + 2);
    }
    grid->addRow("State", stateLabel_);
    grid->addRow("X coordinate", xLabel_);
    grid->addRow("Y coordinate", yLabel_);
    grid->addRow("Heading", headingLabel_);
    grid->addRow("Left speed", leftLabel_);
    grid->addRow("Right speed", rightLabel_);
    grid->addRow("ROSA speed", speedLabel_);
    grid->addRow("Position from", sourceLabel_);
    grid->addRow("From lander", landerLabel_);
    grid->setVerticalSpacing(2);

    auto* left = new QWidget;
    auto* leftLayout = new QVBoxLayout(left);
    leftLayout->setContentsMargins(0, 0, 4, 0);
    leftLayout->addWidget(linkBox);
    leftLayout->addWidget(modeBox);
    leftLayout->addLayout(settingsRow);
    leftLayout->addStretch();
    // The controls scroll when the screen is short (an 800 px netbook): STOP stays above
    // them, always in view.
    auto* leftScroll = new QScrollArea;
    leftScroll->setObjectName("controlsScroll");
    leftScroll->setWidget(left);
    leftScroll->setWidgetResizable(true);
    leftScroll->setFrameShape(QFrame::NoFrame);
    leftScroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    leftScroll->setMinimumWidth(left->sizeHint().width() + 20);
    leftScroll->setMaximumWidth(460);
    auto* leftColumn = new QWidget;
    auto* leftColumnLayout = new QVBoxLayout(leftColumn);
    leftColumnLayout->setContentsMargins(0, 0, 0, 0);
    leftColumnLayout->addWidget(stopButton_);
    leftColumnLayout->addWidget(leftScroll, 1);
    leftColumn->setMaximumWidth(460);

    map_ = new MapWidget(controller_);
    auto* wholeTether = new QCheckBox("Show the whole tether circle");
    wholeTether->setObjectName("wholeTether");
    connect(wholeTether, &QCheckBox::toggled, map_, &MapWidget::setWholeTether);
    auto* clearTrack = new QPushButton("Clear track");
    connect(clearTrack, &QPushButton::clicked, &controller_, &Controller::clearTrack);
    log_ = new QPlainTextEdit;
    log_->setObjectName("log");
    log_->setReadOnly(true);
    log_->setLineWrapMode(QPlainTextEdit::WidgetWidth);  // long reasons wrap, never cut
    log_->setMaximumBlockCount(500);
    log_->setMinimumWidth(280);
    auto* right = new QWidget;
    auto* rightLayout = new QVBoxLayout(right);
    auto* mapRow = new QHBoxLayout;
    mapRow->addWidget(wholeTether);
    mapRow->addStretch();
    mapRow->addWidget(clearTrack);
    rightLayout->addWidget(map_, 1);
    rightLayout->addLayout(mapRow);
    // Status beside the log, under the map: in view whatever the left column scrolls to.
    auto* bottomRow = new QHBoxLayout;
    statusBox->setFixedWidth(460);  // a stale value's longer text wraps; nothing shifts
    bottomRow->addWidget(statusBox);
    bottomRow->addWidget(log_, 1);
    rightLayout->addLayout(bottomRow);
    // The last message has the width of status and log together, in two lines kept for it.
    auto* messageRow = new QHBoxLayout;
    auto* messageTitle = new QLabel("Last message");
    messageTitle->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    messageRow->addWidget(messageTitle, 0, Qt::AlignTop);
    messageRow->addWidget(reasonLabel_, 1);
    rightLayout->addLayout(messageRow);

    auto* central = new QWidget;
    auto* layout = new QHBoxLayout(central);
    layout->addWidget(leftColumn);
    layout->addWidget(right, 1);
    setCentralWidget(central);
    // The status bar is there from the start, so that a message in it never takes its
    // height from the map.
    statusBar()->setSizeGripEnabled(false);
    statusBar()->setObjectName("statusBar");

    connect(connectButton_, &QPushButton::clicked, this, &MainWindow::showConnectDialog);
    connect(linkButton_, &QPushButton::clicked, &controller_, &Controller::linkRover);
    connect(startButton_, &QPushButton::clicked, &controller_, &Controller::start);
    connect(parametersButton_, &QPushButton::clicked, this, [this] {
        parameterDialog_->setParameters(controller_.parameters());
        parameterDialog_->open();
    });
    connect(accelerationsButton_, &QPushButton::clicked, this, [this] {
        accelerationDialog_->setAccelerations(controller_.accelerations());
        accelerationDialog_->open();
    });
    connect(parameterDialog_, &ParameterDialog::parametersChosen, &controller_,
            &Controller::setParameters);
    connect(accelerationDialog_, &AccelerationDialog::accelerationsChosen, &controller_,
            &Controller::setAccelerations);
    connect(&controller_, &Controller::statusChanged, this, &MainWindow::refreshStatus);
    connect(&controller_, &Controller::connectionChanged, this, &MainWindow::refreshButtons);
    connect(&controller_, &Controller::roverLinkChanged, this, &MainWindow::refreshButtons);
    connect(&controller_, &Controller::linkStateChanged, this, [this] {
        refreshButtons();
        refreshStatus();
    });
    connect(&controller_, &Controller::fixesChanged, map_, qOverload<>(&QWidget::update));
    connect(&controller_, &Controller::logMessage, this, [this](const QString& text) {
        log_->appendPlainText(QTime::currentTime().toString("HH:mm:ss  ") + text);
    });
    connect(&controller_, &Controller::replyReceived, this,
            [this](const QString& kind, const QString&, const QString& reason) {
                if (kind != "accepted" && !reason.isEmpty())
                    statusBar()->showMessage(reason, 8000);
                refreshStatus();  // "Last message" is the controller's
            });
    refreshButtons();
}

QDoubleSpinBox* MainWindow::input(const char* name, double lo, double hi, double value,
                                  const QString& suffix) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setDecimals(1);
    s->setValue(value);
    s->setSuffix(suffix);
    s->setSingleStep(10);
    return s;
}

QWidget* MainWindow::buildModePages() {
    auto* pages = new QStackedWidget;
    auto page = [&](std::initializer_list<std::pair<const char*, QWidget*>> rows) {
        auto* w = new QWidget;
        auto* form = new QFormLayout(w);
        form->setContentsMargins(0, 0, 0, 0);
        for (const auto& [text, widget] : rows)
            form->addRow(text, widget);
        pages->addWidget(w);
    };
    const QString mms = " mm/s", mm = " mm", degs = " deg/s", deg = " deg";
    basicLeft_ = input("basicLeft", -1000, 1000, 100, mms);
    basicRight_ = input("basicRight", -1000, 1000, 100, mms);
    page({{"Left track speed", basicLeft_}, {"Right track speed", basicRight_}});
    straightSpeed_ = input("straightSpeed", -1000, 1000, 100, mms);
    page({{"Speed (+ forward, - backward)", straightSpeed_}});
    distanceSpeed_ = input("distanceSpeed", -1000, 1000, 100, mms);
    distanceDistance_ = input("distanceDistance", 0, 100000, 1000, mm);
    page({{"Speed (+ forward, - backward)", distanceSpeed_}, {"Distance", distanceDistance_}});
    turnRadius_ = input("turnRadius", -100000, 100000, 500, mm);
    turnOmega_ = input("turnOmega", -180, 180, -10, degs);
    page({{"Radius (+ right, - left)", turnRadius_}, {"Angular speed (+ CCW)", turnOmega_}});
    angleRadius_ = input("angleRadius", -100000, 100000, 500, mm);
    angleOmega_ = input("angleOmega", -180, 180, -10, degs);
    angleAngle_ = input("angleAngle", 0, 3600, 90, deg);
    page({{"Radius (+ right, - left)", angleRadius_},
          {"Angular speed (+ CCW)", angleOmega_},
          {"Angle (absolute value)", angleAngle_}});
    arcX_ = input("arcX", -100000, 100000, 1000, mm);
    arcY_ = input("arcY", -100000, 100000, 1000, mm);
    arcSpeed_ = input("arcSpeed", 1, 1000, 100, mms);
    page({{"Target X", arcX_}, {"Target Y", arcY_}, {"Speed", arcSpeed_}});
    faceX_ = input("faceX", -100000, 100000, 0, mm);
    faceY_ = input("faceY", -100000, 100000, 0, mm);
    faceRadius_ = input("faceRadius", 0, 100000, 0, mm);
    faceMinRadius_ = new QCheckBox("minimum turn radius");
    faceMinRadius_->setObjectName("faceMinRadius");
    faceMinRadius_->setChecked(true);
    faceRadius_->setEnabled(false);
    connect(faceMinRadius_, &QCheckBox::toggled, faceRadius_, &QWidget::setDisabled);
    faceTail_ = new QCheckBox("tail first (back to the lander)");
    faceTail_->setObjectName("faceTail");
    faceSpeed_ = input("faceSpeed", 1, 1000, 100, mms);
    faceOmega_ = input("faceOmega", 1, 180, 20, degs);
    auto* radiusRow = new QWidget;
    auto* rr = new QHBoxLayout(radiusRow);
    rr->setContentsMargins(0, 0, 0, 0);
    rr->addWidget(faceRadius_);
    rr->addWidget(faceMinRadius_);
    page({{"Target X", faceX_},
          {"Target Y", faceY_},
          {"Radius", radiusRow},
          {"", faceTail_},
          {"Speed", faceSpeed_},
          {"Turn rate", faceOmega_}});
    return pages;
}

DriveCommand MainWindow::commandFromInputs() const {
    DriveCommand c;
    switch (modeCombo_->currentIndex()) {
        case 0:
            c.mode = DriveMode::Basic;
            c.left_mm_s = basicLeft_->value();
            c.right_mm_s = basicRight_->value();
            break;
        case 1:
            c.mode = DriveMode::Straight;
            c.speed_mm_s = straightSpeed_->value();
            break;
        case 2:
            c.mode = DriveMode::StraightDistance;
            c.speed_mm_s = distanceSpeed_->value();
            c.distance_mm = distanceDistance_->value();
            break;
        case 3:
            c.mode = DriveMode::Turn;
            c.radius_mm = turnRadius_->value();
            c.omega_deg_s = turnOmega_->value();
            break;
        case 4:
            c.mode = DriveMode::TurnAngle;
            c.radius_mm = angleRadius_->value();
            c.omega_deg_s = angleOmega_->value();
            c.angle_deg = angleAngle_->value();
            break;
        case 5:
            c.mode = DriveMode::ArcTo;
            c.x_mm = arcX_->value();
            c.y_mm = arcY_->value();
            c.speed_mm_s = arcSpeed_->value();
            break;
        default:
            c.mode = DriveMode::FacePoint;
            c.x_mm = faceX_->value();
            c.y_mm = faceY_->value();
            if (!faceMinRadius_->isChecked())
                c.face_radius_mm = faceRadius_->value();
            c.tail_first = faceTail_->isChecked();
            c.speed_mm_s = faceSpeed_->value();
            c.omega_deg_s = faceOmega_->value();
            break;
    }
    return c;
}

void MainWindow::showConnectDialog() {
    auto* dialog = new ConnectDialog(controller_.settings(), this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog, &QDialog::accepted, this, [this, dialog] {
        // A failure stays in the connection line (controller.linkText()) until the next try.
        if (controller_.connectToHub(dialog->settings()))
            controller_.linkRover();  // set up the link to ROSA straight away
        refreshButtons();
    });
    dialog->open();
}

void MainWindow::go() {
    if (!controller_.drive(commandFromInputs()))
        statusBar()->showMessage(controller_.lastError(), 8000);
}

void MainWindow::stopNow() {
    if (!controller_.stop())
        statusBar()->showMessage("STOP not sent: " + controller_.lastError(), 8000);
}

void MainWindow::refreshButtons() {
    using LinkState = Controller::LinkState;
    const LinkState state = controller_.linkState();
    const bool connected = state != LinkState::NotConnected && state != LinkState::HubLost;
    const bool live = state == LinkState::Linked;
    linkButton_->setEnabled(connected);
    // Only a rover that answers can be commanded; STOP is always offered.
    startButton_->setEnabled(live);
    goButton_->setEnabled(live);
    parametersButton_->setEnabled(live);
    accelerationsButton_->setEnabled(live);
    const QString text = controller_.linkText();
    connectionLabel_->setText(text);
    using Lamp = app_widgets::ConnectionLamp::State;
    switch (state) {
        case LinkState::NotConnected:
            lamp_->setState(controller_.lastError().isEmpty() ? Lamp::Off : Lamp::Alarm, text);
            break;
        case LinkState::NotLinked:
            lamp_->setState(Lamp::Waiting, text);
            break;
        case LinkState::Linked:
            lamp_->setState(Lamp::Live, text);
            break;
        case LinkState::HubLost:
        case LinkState::RoverSilent:
            lamp_->setState(Lamp::Alarm, text);
            break;
    }
    refreshTitle();
}

void MainWindow::refreshTitle() {
    using LinkState = Controller::LinkState;
    QString state;
    switch (controller_.linkState()) {
        case LinkState::NotConnected:
            state = "not connected";
            break;
        case LinkState::HubLost:
            state = "hub lost";
            break;
        case LinkState::NotLinked:
            state = "not linked";
            break;
        case LinkState::Linked:
            state = controller_.status() ? QString::fromStdString(controller_.status()->state)
                                         : QString("linked");
            break;
        case LinkState::RoverSilent:
            state = controller_.settings().rover + " NOT RESPONDING";
            break;
    }
    setWindowTitle("ROSA Ground Station — " + state);
}

void MainWindow::refreshStatus() {
    const auto& st = controller_.status();
    if (st) {
        // A status older than its limit is greyed with its age: the rover may be elsewhere.
        const std::optional<Duration> stale = controller_.staleStatusAge();
        auto n = [](double v, const char* unit) { return QString::number(v, 'f', 1) + unit; };
        const QString state =
            QString::fromStdString(st->state) +
            (st->mode.empty() ? "" : " (" + Controller::modeTitle(st->mode) + ")");
        if (stale) {
            stateLabel_->setText(QString("NOT RESPONDING — last seen %1, %2 ago")
                                     .arg(state, QString::fromStdString(formatAge(*stale))));
            stateLabel_->setStyleSheet("color: #c62828; font-weight: bold;");
            stateLabel_->setProperty("stale", true);
        } else {
            app_widgets::showValue(stateLabel_, state, std::nullopt);
        }
        app_widgets::showValue(xLabel_, n(st->pose.x_mm, " mm"), stale);
        app_widgets::showValue(yLabel_, n(st->pose.y_mm, " mm"), stale);
        app_widgets::showValue(headingLabel_, n(mobility::radToDeg(st->pose.heading_rad), " deg"),
                               stale);
        app_widgets::showValue(leftLabel_, n(st->track_speeds.left_mm_s, " mm/s"), stale);
        app_widgets::showValue(rightLabel_, n(st->track_speeds.right_mm_s, " mm/s"), stale);
        app_widgets::showValue(
            speedLabel_,
            n(st->speed_mm_s, " mm/s") + "  (average " + n(st->average_speed_mm_s, " mm/s") + ")",
            stale);
        app_widgets::showValue(sourceLabel_, QString::fromStdString(st->position_source), stale);
        app_widgets::showValue(landerLabel_,
                               n(st->distance_from_lander_mm / 1000.0, " m") +
                                   QString(" of %1 m").arg(st->geofence.reach_mm / 1000.0),
                               stale);
    }
    // What the rover said last, greyed with its age once something newer holds.
    if (controller_.message().isEmpty())
        app_widgets::showValue(reasonLabel_, "–", std::nullopt);
    else
        app_widgets::showValue(reasonLabel_, controller_.message(), controller_.messageAge());
    reasonLabel_->setToolTip(reasonLabel_->text());
    connectionLabel_->setText(controller_.linkText());  // the age in it grows
    refreshTitle();
    map_->update();
}

}  // namespace rosa::ground_station
