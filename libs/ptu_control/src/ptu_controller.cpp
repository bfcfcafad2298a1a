#include "rosa/ptu_control/ptu_controller.h"

#include <QCoreApplication>
#include <QMetaObject>

namespace rosa::ptu {

namespace {
constexpr const char* kLastPortKey = "ptu/lastPort";
}

PtuController::PtuController(QObject* parent, QSettings* settings, DriverOptions options,
                             const Clock* clock)
    : QObject(parent),
      clock_(clock ? clock : &SteadyClock::instance()),
      positionFresh_(*clock_, std::chrono::milliseconds(250)),
      settings_(settings),
      options_(options) {
    freshnessTimer_.setInterval(250);
    connect(&freshnessTimer_, &QTimer::timeout, this, &PtuController::checkFreshness);
    freshnessTimer_.start();
    if (settings_ == nullptr) {
        ownSettings_ =
            std::make_unique<QSettings>(QStringLiteral("ROSA"), QStringLiteral("PTU Control"));
        settings_ = ownSettings_.get();
    }
    pollTimer_.setInterval(250);
    connect(&pollTimer_, &QTimer::timeout, this, &PtuController::poll);
    retryTimer_.setInterval(1000);
    connect(&retryTimer_, &QTimer::timeout, this, [this] {
        if (state_ != State::Lost || busyJobs_ > 0)
            return;
        post([this] {
            try {
                if (!driver_)
                    return;           // disconnected meanwhile
                driver_->position();  // opens the port again and runs the start-up
                const PtuInfo info = driver_->info();
                const AngleRange pan = driver_->panRange(), tilt = driver_->tiltRange();
                const QString description = QString::fromStdString(driver_->description());
                onUi([this, info, pan, tilt, description] {
                    info_ = info;
                    panRange_ = pan;
                    tiltRange_ = tilt;
                    emit logLine(QStringLiteral("-- link back: %1").arg(description));
                    setState(State::Connected);
                    emit infoChanged();
                });
            } catch (const std::exception&) {
                // still gone; the next tick tries again
            }
        });
    });
    worker_ = std::thread([this] { workerLoop(); });
}

PtuController::~PtuController() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        jobs_.clear();
    }
    wake_.notify_all();
    worker_.join();
}

std::vector<PtuController::PortEntry> PtuController::availablePorts() {
    std::vector<PortEntry> out;
    for (const auto& p : serial::listSerialPorts()) {
        out.push_back({QString::fromStdString(p.path), QString::fromStdString(p.description)});
    }
    return out;
}

QString PtuController::lastPort() const {
    return settings_->value(kLastPortKey).toString();
}

QString PtuController::stateText(State state) {
    switch (state) {
        case State::Disconnected:
            return QStringLiteral("Disconnected");
        case State::Connecting:
            return QStringLiteral("Connecting…");
        case State::Connected:
            return QStringLiteral("Connected");
        case State::Lost:
            return QStringLiteral("Link lost – retrying");
    }
    return {};
}

void PtuController::setPollInterval(int ms) {
    pollTimer_.setInterval(ms);
    const bool known = positionFresh_.known();
    positionFresh_ = Freshness(*clock_, std::chrono::milliseconds(ms));
    if (known)
        positionFresh_.touch();
}

std::optional<Duration> PtuController::positionStaleAge() const {
    if (!positionFresh_.stale())
        return std::nullopt;
    return positionFresh_.age();
}

void PtuController::checkFreshness() {
    const bool stale = positionFresh_.stale();
    if (stale || stale != wasStale_)
        emit freshnessChanged();
    wasStale_ = stale;
}

void PtuController::workerLoop() {
    for (;;) {
        Job job;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
            if (stopping_)
                return;
            job = std::move(jobs_.front());
            jobs_.pop_front();
        }
        job();
    }
}

void PtuController::post(Job job, bool counted, bool first) {
    if (counted) {
        if (busyJobs_++ == 0)
            emit busyChanged(true);
    }
    {
        std::lock_guard lock(mutex_);
        Job wrapped = [this, job = std::move(job), counted] {
            job();
            if (counted) {
                onUi([this] {
                    if (--busyJobs_ == 0)
                        emit busyChanged(false);
                });
            }
        };
        if (first)
            jobs_.push_front(std::move(wrapped));
        else
            jobs_.push_back(std::move(wrapped));
    }
    wake_.notify_one();
}

void PtuController::onUi(std::function<void()> fn) {
    QMetaObject::invokeMethod(this, std::move(fn), Qt::QueuedConnection);
}

void PtuController::setState(State state) {
    if (state == state_)
        return;
    state_ = state;
    if (state == State::Connected) {
        pollTimer_.start();
        retryTimer_.stop();
    } else if (state == State::Lost) {
        pollTimer_.stop();
        retryTimer_.start();
    } else {
        pollTimer_.stop();
        retryTimer_.stop();
    }
    emit stateChanged(state);
}

// Runs on the worker thread: a typed error becomes the operator's message.
void PtuController::handleFailure(const std::exception& e) {
    QString message = QString::fromStdString(e.what());
    const bool lost = dynamic_cast<const LinkLostError*>(&e) != nullptr;
    if (lost) {
        // The driver's text names the port, and so does the byte stream's inside it: say
        // it once, with what happened and what comes next.
        const QString description =
            driver_ ? QString::fromStdString(driver_->description()) : QString();
        QString reason = message;
        const QString tag = description + QStringLiteral(": ");
        if (!description.isEmpty() && reason.lastIndexOf(tag) >= 0)
            reason = reason.mid(reason.lastIndexOf(tag) + tag.size());
        reason.remove(QStringLiteral("; the next command tries to open it again"));
        message = QStringLiteral("Link to the PTU on %1 lost: %2; retrying every second")
                      .arg(description.isEmpty() ? port_ : description, reason);
    }
    onUi([this, message, lost] {
        lastError_ = message;
        emit logLine(QStringLiteral("!! ") + message);
        emit errorOccurred(message);
        if (lost && state_ == State::Connected)
            setState(State::Lost);
    });
}

void PtuController::publishInfo() {
    const PtuInfo info = driver_->info();
    const AngleRange pan = driver_->panRange(), tilt = driver_->tiltRange();
    onUi([this, info, pan, tilt] {
        info_ = info;
        panRange_ = pan;
        tiltRange_ = tilt;
        emit infoChanged();
    });
}

void PtuController::connectTo(const QString& path) {
    const QString trimmed = path.trimmed();
    if (trimmed.isEmpty()) {
        emit errorOccurred(QStringLiteral("Choose a port or type a path first."));
        return;
    }
    port_ = trimmed;
    setState(State::Connecting);
    emit logLine(QStringLiteral("-- connecting to %1 (9600 8N1)").arg(trimmed));
    const std::string p = trimmed.toStdString();
    const DriverOptions options = options_;
    post([this, p, options] {
        try {
            auto driver = std::make_unique<Driver>(
                [p] { return serial::openSerialPort(p, serial::ptuSerialSettings()); }, options);
            driver->connect();
            driver_ = std::move(driver);
            const std::string description = driver_->description();
            const std::string firmware = driver_->info().firmware;
            publishInfo();
            onUi([this, description, firmware] {
                settings_->setValue(kLastPortKey, port_);
                emit logLine(QStringLiteral("-- connected: %1; %2")
                                 .arg(QString::fromStdString(description),
                                      QString::fromStdString(firmware)));
                setState(State::Connected);
                poll();
            });
        } catch (const std::exception& e) {
            const QString message = QString::fromStdString(e.what());
            onUi([this, message] {
                lastError_ = message;
                emit logLine(QStringLiteral("!! ") + message);
                emit errorOccurred(message);
                setState(State::Disconnected);
            });
        }
    });
}

void PtuController::disconnectPtu() {
    post([this] {
        driver_.reset();
        onUi([this] {
            emit logLine(QStringLiteral("-- disconnected"));
            positionFresh_.reset();
            setState(State::Disconnected);
        });
    });
}

void PtuController::poll() {
    if (state_ != State::Connected || pollPending_ || busyJobs_ > 0)
        return;
    pollPending_ = true;
    post(
        [this] {
            try {
                if (!driver_)
                    throw PtuError("not connected");
                const Angles at = driver_->position();
                const Angles target = driver_->target();
                const bool panMoving = driver_->toPositions(Axis::Pan, at.panDeg) !=
                                       driver_->toPositions(Axis::Pan, target.panDeg);
                const bool tiltMoving = driver_->toPositions(Axis::Tilt, at.tiltDeg) !=
                                        driver_->toPositions(Axis::Tilt, target.tiltDeg);
                onUi([this, at, target, panMoving, tiltMoving] {
                    pollPending_ = false;
                    positionFresh_.touch();
                    panDeg_ = at.panDeg;
                    tiltDeg_ = at.tiltDeg;
                    panTargetDeg_ = target.panDeg;
                    tiltTargetDeg_ = target.tiltDeg;
                    panMoving_ = panMoving;
                    tiltMoving_ = tiltMoving;
                    emit positionChanged(at.panDeg, at.tiltDeg, target.panDeg, target.tiltDeg);
                });
            } catch (const std::exception& e) {
                onUi([this] { pollPending_ = false; });
                handleFailure(e);
            }
        },
        false);
}

void PtuController::sendCommand(const QString& command) {
    const QString text = command.trimmed();
    if (text.isEmpty())
        return;
    if (state_ != State::Connected) {
        emit errorOccurred(
            QStringLiteral("Not connected: connect to the PTU before sending commands."));
        return;
    }
    emit logLine(QStringLiteral("> ") + text);
    const std::string c = text.toStdString();
    post([this, c] {
        try {
            if (!driver_)
                throw PtuError("not connected");
            const std::string reply = driver_->raw(c);
            publishInfo();
            onUi([this, reply] {
                emit logLine(QStringLiteral("< ") + QString::fromStdString(reply));
            });
        } catch (const std::exception& e) {
            handleFailure(e);
        }
    });
}

void PtuController::moveTo(std::optional<double> panDeg, std::optional<double> tiltDeg) {
    if (state_ != State::Connected) {
        emit errorOccurred(QStringLiteral("Not connected: connect to the PTU before moving it."));
        return;
    }
    // A position outside the unit's range (or not a number) is refused here, with the
    // range, and never sent: the PTU does not move. The driver checks again (fail closed).
    auto outside = [](std::optional<double> deg, AngleRange range) {
        return deg && !(*deg >= range.min && *deg <= range.max);
    };
    const bool rangesKnown = info_.pan.arcsecPerPosition > 0 && info_.tilt.arcsecPerPosition > 0;
    if (rangesKnown && (outside(panDeg, panRange_) || outside(tiltDeg, tiltRange_))) {
        const bool pan = outside(panDeg, panRange_);
        const AngleRange range = pan ? panRange_ : tiltRange_;
        const QString message =
            QStringLiteral("%1 %2° is outside the PTU's range %3° … %4°: nothing was sent")
                .arg(pan ? QStringLiteral("Pan") : QStringLiteral("Tilt"))
                .arg(pan ? *panDeg : *tiltDeg, 0, 'f', 2)
                .arg(range.min, 0, 'f', 2)
                .arg(range.max, 0, 'f', 2);
        lastError_ = message;
        emit logLine(QStringLiteral("!! ") + message);
        emit errorOccurred(message);
        return;
    }
    QStringList what;
    if (panDeg)
        what << QStringLiteral("pan %1°").arg(*panDeg, 0, 'f', 2);
    if (tiltDeg)
        what << QStringLiteral("tilt %1°").arg(*tiltDeg, 0, 'f', 2);
    emit logLine(QStringLiteral("-- move to ") + what.join(QStringLiteral(", ")));
    post([this, panDeg, tiltDeg] {
        try {
            if (!driver_)
                throw PtuError("not connected");
            driver_->moveTo(panDeg, tiltDeg);
        } catch (const std::exception& e) {
            handleFailure(e);
        }
    });
}

void PtuController::flush() {
    if (state_ != State::Connected)
        return;
    emit logLine(QStringLiteral("-- flush: input discarded"));
    post([this] {
        try {
            if (!driver_)
                throw PtuError("not connected");
            driver_->flushInput();
        } catch (const std::exception& e) {
            handleFailure(e);
        }
    });
}

void PtuController::reset() {
    if (state_ != State::Connected) {
        emit errorOccurred(
            QStringLiteral("Not connected: connect to the PTU before resetting it."));
        return;
    }
    emit logLine(
        QStringLiteral("> R  (reset: the axes run to their stops; this takes tens of seconds)"));
    post([this] {
        try {
            if (!driver_)
                throw PtuError("not connected");
            driver_->reset();
            publishInfo();
            onUi([this] { emit logLine(QStringLiteral("< * reset done, limits measured again")); });
        } catch (const std::exception& e) {
            handleFailure(e);
        }
    });
}

void PtuController::halt() {
    if (state_ != State::Connected) {
        emit errorOccurred(QStringLiteral("Halt not sent: the PTU is not connected."));
        return;
    }
    emit logLine(QStringLiteral("> H  (halt)"));
    emit haltSent();
    // Ahead of every queued move: a halt must not wait behind what it is meant to stop.
    post(
        [this] {
            try {
                if (!driver_)
                    throw PtuError("not connected");
                driver_->halt();
            } catch (const std::exception& e) {
                handleFailure(e);
            }
        },
        true, true);
}

}  // namespace rosa::ptu
