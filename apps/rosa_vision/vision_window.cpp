#include "vision_window.h"

#include <QCheckBox>
#include <QDateTime>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QPixmap>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace rosa::vision {

VisionWindow::VisionWindow(VisionController& controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
    setWindowTitle("ROSA Vision");

    // The thesis's row: Hub IP, port, Connect; Start, Stop, Show; Store Image, the base.
    auto* hubBox = new QGroupBox("Hub");
    auto* hubRow = new QHBoxLayout(hubBox);
    hubHost_ = new QLineEdit(controller_.hubHost());
    hubHost_->setObjectName("hubHost");
    hubPort_ = new QSpinBox;
    hubPort_->setRange(1, 65535);
    hubPort_->setValue(controller_.hubPort());
    secret_ = new QLineEdit(controller_.secretFile());
    secret_->setPlaceholderText("secret file");
    auto* browse = new QPushButton("...");
    browse->setToolTip("Choose the hub's secret file");
    connect_ = new QPushButton("Connect");
    lamp_ = new app_widgets::ConnectionLamp;
    hubRow->addWidget(new QLabel("Hub IP"));
    hubRow->addWidget(hubHost_, 2);
    hubRow->addWidget(new QLabel("Port"));
    hubRow->addWidget(hubPort_);
    hubRow->addWidget(secret_, 2);
    hubRow->addWidget(browse);
    hubRow->addWidget(connect_);
    hubRow->addWidget(lamp_);

    auto* imageBox = new QGroupBox("Images");
    auto* imageRow = new QHBoxLayout(imageBox);
    rate_ = new QDoubleSpinBox;
    rate_->setRange(0.1, 30);
    rate_->setDecimals(1);
    rate_->setSuffix(" fps");
    rate_->setValue(controller_.rateHz());
    start_ = new QPushButton("Start");
    stop_ = new QPushButton("Stop");
    show_ = new QPushButton("Show");
    show_->setCheckable(true);
    show_->setChecked(controller_.show());
    store_ = new QCheckBox("Store Image");
    store_->setChecked(controller_.storeImages());
    base_ = new QLineEdit(controller_.imageBase());
    base_->setToolTip("Image name base: stored as <base><number>.jpg");
    folder_ = new QLineEdit(controller_.storeFolder());
    folder_->setPlaceholderText("folder for stored images");
    auto* chooseFolder = new QPushButton("...");
    chooseFolder->setToolTip("Choose the folder for stored images");
    imageRow->addWidget(rate_);
    imageRow->addWidget(start_);
    imageRow->addWidget(stop_);
    imageRow->addWidget(show_);
    imageRow->addSpacing(12);
    imageRow->addWidget(store_);
    imageRow->addWidget(new QLabel("Image name base"));
    imageRow->addWidget(base_, 1);
    imageRow->addWidget(folder_, 2);
    imageRow->addWidget(chooseFolder);

    image_ = new QLabel;
    image_->setMinimumSize(640, 480);
    image_->setAlignment(Qt::AlignCenter);
    image_->setStyleSheet("background: #202020; color: #a0a0a0;");
    image_->setText("No image");

    figures_ = new QLabel;
    frameInfo_ = new QLabel;
    camera_ = new QLabel;
    storeStatus_ = new QLabel;
    error_ = new QLabel;
    error_->setStyleSheet("color: #b00000;");
    error_->setWordWrap(true);
    auto* info = new QFormLayout;
    info->addRow("Stream", figures_);
    info->addRow("Frame", frameInfo_);
    info->addRow("Camera", camera_);
    info->addRow("Stored", storeStatus_);

    auto* layout = new QVBoxLayout(this);
    layout->addWidget(hubBox);
    layout->addWidget(imageBox);
    layout->addWidget(image_, 1);
    layout->addLayout(info);
    layout->addWidget(error_);

    connect(browse, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, "Hub secret file", secret_->text());
        if (!path.isEmpty())
            secret_->setText(path);
    });
    connect(chooseFolder, &QPushButton::clicked, this, [this] {
        const QString path =
            QFileDialog::getExistingDirectory(this, "Store images in", folder_->text());
        if (!path.isEmpty()) {
            folder_->setText(path);
            takeSettings();
        }
    });
    connect(connect_, &QPushButton::clicked, this, &VisionWindow::toggleConnection);
    connect(start_, &QPushButton::clicked, this, [this] {
        takeSettings();
        controller_.startReceiving();
    });
    connect(stop_, &QPushButton::clicked, &controller_, &VisionController::stopReceiving);
    connect(show_, &QPushButton::toggled, &controller_, &VisionController::setShow);
    connect(store_, &QCheckBox::toggled, this, [this](bool on) {
        takeSettings();
        controller_.setStoreImages(on);
    });
    connect(base_, &QLineEdit::editingFinished, this, &VisionWindow::takeSettings);
    connect(folder_, &QLineEdit::editingFinished, this, &VisionWindow::takeSettings);
    connect(rate_, qOverload<double>(&QDoubleSpinBox::valueChanged), &controller_,
            &VisionController::setRateHz);
    connect(&controller_, &VisionController::frameChanged, this, &VisionWindow::showFrame);
    connect(&controller_, &VisionController::statsChanged, this, &VisionWindow::showStats);
    connect(&controller_, &VisionController::connectionChanged, this, &VisionWindow::showButtons);
    connect(&controller_, &VisionController::receivingChanged, this, &VisionWindow::showButtons);
    connect(&controller_, &VisionController::errorOccurred, error_, &QLabel::setText);
    showButtons();
    showStats();
}

void VisionWindow::takeSettings() {
    if (base_->text() != controller_.imageBase())
        controller_.setImageBase(base_->text());
    if (folder_->text() != controller_.storeFolder())
        controller_.setStoreFolder(folder_->text());
}

void VisionWindow::toggleConnection() {
    if (controller_.isConnected()) {
        controller_.disconnectHub();
        return;
    }
    controller_.setHubHost(hubHost_->text().trimmed());
    controller_.setHubPort(hubPort_->value());
    controller_.setSecretFile(secret_->text().trimmed());
    if (controller_.connectHub())
        error_->clear();
}

void VisionWindow::showButtons() {
    const bool connected = controller_.isConnected();
    connect_->setText(connected ? "Disconnect" : "Connect");
    hubHost_->setEnabled(!connected);
    hubPort_->setEnabled(!connected);
    secret_->setEnabled(!connected);
    start_->setEnabled(connected && !controller_.receiving());
    stop_->setEnabled(connected && controller_.receiving());
    showStats();
}

void VisionWindow::showFrame() {
    const auto& frame = controller_.lastFrame();
    if (frame) {
        // The capture time and pose show whether or not the picture does.
        const auto& h = frame->header;
        const QString when = QDateTime::fromMSecsSinceEpoch(h.captureTimeUs / 1000, Qt::UTC)
                                 .toString("yyyy-MM-dd hh:mm:ss.zzz 'UTC'");
        const QString pose = h.pose.valid ? QString("x %1 mm, y %2 mm, heading %3 deg")
                                                .arg(h.pose.xMm, 0, 'f', 0)
                                                .arg(h.pose.yMm, 0, 'f', 0)
                                                .arg(h.pose.headingDeg, 0, 'f', 1)
                                          : QString("pose unknown (no odometry)");
        frameInfo_->setText(QString("#%1  %2x%3  taken %4  at %5")
                                .arg(h.sequence)
                                .arg(h.width)
                                .arg(h.height)
                                .arg(when, pose));
    }
    if (!controller_.show() || !frame) {
        image_->setPixmap({});
        image_->setText(controller_.show() ? "No image" : "Show is off");
        return;
    }
    QImage image;
    if (!image.loadFromData(frame->jpeg.data(), static_cast<int>(frame->jpeg.size()), "JPG")) {
        image_->setText("The frame is not a readable JPEG");
        return;
    }
    image_->setPixmap(QPixmap::fromImage(image).scaled(image_->size(), Qt::KeepAspectRatio,
                                                       Qt::SmoothTransformation));
}

void VisionWindow::showStats() {
    const Lamp lamp = controller_.lamp();
    using State = app_widgets::ConnectionLamp::State;
    switch (lamp) {
        case Lamp::Off:
            lamp_->setState(State::Off, "not connected");
            break;
        case Lamp::Waiting:
            lamp_->setState(State::Waiting, controller_.receiving() ? "waiting for frames"
                                                                    : "connected, not receiving");
            break;
        case Lamp::Live:
            lamp_->setState(State::Live, "frames arrive");
            break;
        case Lamp::Stale:
            lamp_->setState(State::Alarm, "stale: no frame lately");
            break;
        case Lamp::Lost:
            lamp_->setState(State::Alarm, "hub link lost, reconnecting");
            break;
    }
    const auto latency = controller_.latencyMs();
    figures_->setText(QString("%1  %2 fps, latency %3, %4 received, %5 dropped")
                          .arg(toString(lamp))
                          .arg(controller_.framesPerSecond(), 0, 'f', 1)
                          .arg(latency ? QString("%1 ms").arg(*latency, 0, 'f', 0) : QString("-"))
                          .arg(controller_.framesReceived())
                          .arg(controller_.droppedFrames()));
    if (const auto status = controller_.cameraStatus()) {
        QString text = QString("%1 (%2)").arg(QString::fromStdString(status->state),
                                              QString::fromStdString(status->source));
        if (!status->reason.empty())
            text += ": " + QString::fromStdString(status->reason);
        // Without frames or a link, the camera's last status is only what it last said.
        const bool old = lamp == Lamp::Stale || lamp == Lamp::Lost;
        camera_->setStyleSheet(old ? "color: #808080;" : "");
        camera_->setText(old ? text + "  (last known)" : text);
    } else {
        camera_->setText("-");
    }
    if (!controller_.storeError().isEmpty()) {
        storeStatus_->setStyleSheet("color: #b00000;");
        storeStatus_->setText(controller_.storeError());
    } else {
        storeStatus_->setStyleSheet({});
        storeStatus_->setText(controller_.framesStored() > 0
                                  ? QString("%1 frames, last %2")
                                        .arg(controller_.framesStored())
                                        .arg(controller_.lastStoredPath())
                                  : QString(controller_.storeImages() ? "none yet" : "off"));
    }
}

}  // namespace rosa::vision
