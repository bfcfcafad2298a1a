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
#include <QPainter>
#include <QPixmap>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include "rosa/core/freshness.h"

namespace rosa::vision {

namespace {
// What the lamp means, in an operator's words.
QString lampWords(Lamp lamp) {
    switch (lamp) {
        case Lamp::Off:
            return "not connected";
        case Lamp::Waiting:
            return "no stream";
        case Lamp::Live:
            return "frames arrive";
        case Lamp::Stale:
            return "STALE: no frames from the rover";
        case Lamp::Lost:
            return "HUB LOST, reconnecting";
    }
    return {};
}
}  // namespace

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
    auto* imageLayout = new QVBoxLayout(imageBox);
    auto* imageRow = new QHBoxLayout;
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
    folder_->setObjectName("storeFolder");
    folder_->setPlaceholderText("folder for stored images");
    folder_->setToolTip(controller_.storeFolder());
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
    // The folder has a row of its own, the window's width: a long path is read whole.
    auto* folderRow = new QHBoxLayout;
    folderRow->addWidget(new QLabel("Folder"));
    folderRow->addWidget(folder_, 1);
    folderRow->addWidget(chooseFolder);
    imageLayout->addLayout(imageRow);
    imageLayout->addLayout(folderRow);

    // 640x480 at most as the thesis shows it, smaller when the screen is: the window fits
    // a 1280x800 screen with its title bar and a panel.
    image_ = new QLabel;
    image_->setObjectName("image");
    image_->setMinimumSize(320, 240);
    image_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    image_->setAlignment(Qt::AlignCenter);
    image_->setStyleSheet("background: #202020; color: #a0a0a0;");
    image_->setText("No image");

    figures_ = new QLabel;
    figures_->setObjectName("figures");
    figures_->setWordWrap(true);
    frameInfo_ = new QLabel;
    frameInfo_->setWordWrap(true);
    camera_ = new QLabel;
    camera_->setWordWrap(true);
    storeStatus_ = new QLabel;
    storeStatus_->setWordWrap(true);
    storeStatus_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    error_ = new QLabel;
    error_->setObjectName("errorLabel");
    error_->setStyleSheet("color: #b00000;");
    error_->setWordWrap(true);
    error_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    // A space kept for it (two lines): nothing moves when one appears.
    error_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    error_->setFixedHeight(2 * error_->fontMetrics().lineSpacing() + 4);
    auto* infoBox = new QWidget;
    infoBox->setMinimumWidth(300);
    auto* info = new QFormLayout(infoBox);
    info->setContentsMargins(0, 0, 0, 0);
    info->setRowWrapPolicy(QFormLayout::WrapLongRows);
    info->addRow("Stream", figures_);
    info->addRow("Frame", frameInfo_);
    info->addRow("Camera", camera_);
    info->addRow("Stored", storeStatus_);
    // The figures beside the picture, not under it: the window stays short.
    auto* middle = new QHBoxLayout;
    middle->addWidget(image_, 3);
    middle->addWidget(infoBox, 2);

    auto* layout = new QVBoxLayout(this);
    layout->addWidget(hubBox);
    layout->addWidget(imageBox);
    layout->addLayout(middle, 1);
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
    connect(&controller_, &VisionController::errorCleared, error_, &QLabel::clear);
    connect(folder_, &QLineEdit::textChanged, folder_, &QLineEdit::setToolTip);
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
    // Not live (stale, the hub lost, stopped): the frame is an old one, greyed with its age.
    const std::optional<Duration> age = controller_.frameStaleAge();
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
        app_widgets::showValue(frameInfo_,
                               QString("#%1  %2x%3  taken %4  at %5")
                                   .arg(h.sequence)
                                   .arg(h.width)
                                   .arg(h.height)
                                   .arg(when, pose),
                               age);
    }
    image_->setProperty("stale", age.has_value());
    if (!controller_.show() || !frame) {
        image_->setPixmap({});
        image_->setText(controller_.show() ? "No image" : "Show is off");
        return;
    }
    QImage image;
    if (!image.loadFromData(frame->jpeg.data(), static_cast<int>(frame->jpeg.size()), "JPG")) {
        image_->setPixmap({});
        image_->setText("The frame is not a readable JPEG");
        return;
    }
    QPixmap shown = QPixmap::fromImage(
        image.scaled(image_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
    if (age) {
        // Grey and faded, with its age across it: it is what the camera saw then.
        QImage grey = shown.toImage().convertToFormat(QImage::Format_Grayscale8);
        grey = grey.convertToFormat(QImage::Format_RGB32);
        QPainter p(&grey);
        p.fillRect(grey.rect(), QColor(128, 128, 128, 110));
        QFont big = p.font();
        big.setPointSizeF(big.pointSizeF() * 1.6);
        big.setBold(true);
        p.setFont(big);
        const QString caption =
            QString("LAST FRAME, %1 OLD\n%2")
                .arg(QString::fromStdString(formatAge(*age)), lampWords(controller_.lamp()));
        const QRect band(0, grey.height() / 2 - 40, grey.width(), 80);
        p.fillRect(band, QColor(0, 0, 0, 150));
        p.setPen(Qt::white);
        p.drawText(band, Qt::AlignCenter, caption);
        p.end();
        shown = QPixmap::fromImage(grey);
    }
    image_->setPixmap(shown);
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
            lamp_->setState(State::Live, lampWords(lamp));
            break;
        case Lamp::Stale:
            lamp_->setState(State::Alarm, lampWords(lamp));
            break;
        case Lamp::Lost:
            lamp_->setState(State::Alarm, lampWords(lamp));
            break;
    }
    // A rate and a latency only while frames arrive; otherwise what is true now (no
    // frames, and since when), the counts kept.
    const auto latency = controller_.latencyMs();
    const std::optional<Duration> age = controller_.frameStaleAge();
    const QString counts = QString("%1 received, %2 dropped")
                               .arg(controller_.framesReceived())
                               .arg(controller_.droppedFrames());
    if (lamp == Lamp::Live) {
        figures_->setText(
            QString("live  %1 fps, latency %2, %3")
                .arg(controller_.framesPerSecond(), 0, 'f', 1)
                .arg(latency ? QString("%1 ms").arg(*latency, 0, 'f', 0) : QString("-"), counts));
        figures_->setStyleSheet({});
    } else {
        QString now = lamp == Lamp::Waiting && controller_.receiving()
                          ? QString("waiting for frames")
                      : lamp == Lamp::Waiting ? QString("not receiving")
                                              : lampWords(lamp);
        if (age)
            now += QString(": no frame for %1").arg(QString::fromStdString(formatAge(*age)));
        figures_->setText(QString("%1; %2").arg(now, counts));
        figures_->setStyleSheet(
            lamp == Lamp::Stale || lamp == Lamp::Lost ? "color: #b00000; font-weight: bold;" : "");
    }
    if (age && controller_.show() && controller_.lastFrame())
        showFrame();  // the age across the picture grows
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
