#include "rosa/marker_control/controller.h"

#include <QMetaObject>

#include <algorithm>

#include "rosa/core/message_types.h"
#include "rosa/hub/server.h"
#include "rosa/marker/driver.h"
#include "rosa/marker/worker.h"

namespace rosa::marker_control {

namespace {
std::size_t index(Led led) {
    return static_cast<std::size_t>(led);
}
}  // namespace

MarkerController::MarkerController(QObject* parent, const Clock* clock)
    : QObject(parent),
      clock_(clock ? clock : &SteadyClock::instance()),
      fresh_(*clock_, std::chrono::seconds(1)) {  // the worker's and rosad's period
    freshnessTimer_.setInterval(250);
    connect(&freshnessTimer_, &QTimer::timeout, this, &MarkerController::checkFreshness);
}

void MarkerController::load(QSettings& s) {
    mode_ = s.value("marker/mode", "serial").toString() == "hub" ? Mode::Hub : Mode::Serial;
    port_ = s.value("marker/port", port_).toString();
    baud_ = s.value("marker/baud", baud_).toInt();
    hubHost_ = s.value("marker/hubHost", hubHost_).toString();
    hubPort_ = s.value("marker/hubPort", hubPort_).toInt();
    secretFile_ = s.value("marker/secretFile", secretFile_).toString();
    target_ = s.value("marker/target", target_).toString();
}

void MarkerController::save(QSettings& s) const {
    s.setValue("marker/mode", mode_ == Mode::Hub ? "hub" : "serial");
    s.setValue("marker/port", port_);
    s.setValue("marker/baud", baud_);
    s.setValue("marker/hubHost", hubHost_);
    s.setValue("marker/hubPort", hubPort_);
    s.setValue("marker/secretFile", secretFile_);
    s.setValue("marker/target", target_);
}

bool MarkerController::responding() const {
    return connected_ && boardReachable_ && fresh_.fresh();
}

std::optional<Duration> MarkerController::staleAge() const {
    if (!connected_ || !fresh_.stale())
        return std::nullopt;
    return fresh_.age();
}

QString MarkerController::statusText() const {
    if (!connected_)
        return lastError_.isEmpty() ? QString("Not connected")
                                    : QString("Not connected: %1").arg(lastError_);
    const QString who = mode_ == Mode::Hub ? activeTarget_ : QString("the board");
    if (const auto age = staleAge())
        return QString("%1 not responding: no board state for %2")
            .arg(who, QString::fromStdString(formatAge(*age)));
    if (!boardReachable_)
        return "Connected to " + location() + " — board not reachable" +
               (boardProblem_.isEmpty() ? QString() : ": " + boardProblem_);
    return "Connected to " + location();
}

void MarkerController::checkFreshness() {
    const bool stale = staleAge().has_value();
    if (stale && !wasStale_)
        fail(mode_ == Mode::Hub
                 ? QString("%1 stopped sending the board's state: is rosad running, and the hub "
                           "reachable? The LEDs shown are the last known.")
                       .arg(activeTarget_)
                 : QString("The board stopped answering on %1.").arg(port_));
    wasStale_ = stale;
    if (stale)
        emit stateChanged();
}

void MarkerController::allOff() {
    for (Led led : rosa::kAllLeds)
        setLedOn(led, false);
}

MarkerController::~MarkerController() {
    disconnectBoard();
}

QString MarkerController::location() const {
    if (!connected_) {
        return {};
    }
    if (mode_ == Mode::Serial) {
        return port_;
    }
    QString text = QString("%1 on %2:%3").arg(activeTarget_, hubHost_).arg(hubPort_);
    if (!boardPort_.isEmpty()) {
        text += QString(" (board on %1)").arg(boardPort_);
    }
    return text;
}

void MarkerController::fail(const QString& message) {
    lastError_ = message;
    emit errorOccurred(message);
}

bool MarkerController::connectBoard() {
    disconnectBoard();
    lastError_.clear();
    const bool ok = mode_ == Mode::Serial ? connectSerial() : connectHub();
    if (!ok) {
        disconnectBoard();
        return false;
    }
    connected_ = true;
    if (store_) {
        save(*store_);
    }
    // Serial: the board just answered. Hub: rosad must answer within the limit, or it is
    // shown as not responding.
    fresh_.touch();
    freshnessTimer_.start();
    if (mode_ == Mode::Hub) {
        refresh();  // rosad answers with the board's state
    }
    emit connectionChanged(true);
    emit stateChanged();
    return true;
}

bool MarkerController::connectSerial() {
    std::unique_ptr<marker::MarkerBoard> board;
    try {
        // Opened here, not on the worker, so that a wrong port or baud shows at once.
        board = marker::MarkerBoard::open(port_.toStdString(), baud_);
        board->identify();
        state_ = board->status();
    } catch (const std::exception& error) {
        fail(QString("No marker board on %1 at %2 baud: %3")
                 .arg(port_)
                 .arg(baud_)
                 .arg(QString::fromStdString(error.what())));
        return false;
    }
    boardReachable_ = true;
    marker::WorkerOptions options;
    options.port = port_.toStdString();
    options.baud = baud_;
    auto first = std::make_shared<std::unique_ptr<marker::MarkerBoard>>(std::move(board));
    worker_ = std::make_unique<marker::BoardWorker>(
        options, SteadyClock::instance(),
        [first, options]() -> std::unique_ptr<marker::MarkerBoard> {
            if (*first) {
                return std::move(*first);
            }
            return marker::MarkerBoard::open(options.port, options.baud, options.driver);
        });
    worker_->setNotify([this] {
        QMetaObject::invokeMethod(
            this, [this] { drainWorker(); }, Qt::QueuedConnection);
    });
    return true;
}

bool MarkerController::connectHub() {
    try {
        if (secretFile_.isEmpty()) {
            throw std::runtime_error("choose the hub's secret file");
        }
        hub::ClientOptions options;
        options.hub = {hubHost_.toStdString(), static_cast<std::uint16_t>(hubPort_)};
        if (hubPort_ < 1 || hubPort_ > 65535) {
            throw std::runtime_error("the hub port must be 1..65535");
        }
        options.secret = hub::readSecretFile(secretFile_.toStdString());
        options.moduleName = moduleName_.toStdString();
        hub_ = std::make_unique<hub::Client>(options);
        hub_->connect();
        activeTarget_ = target_;
        if (activeTarget_.isEmpty()) {
            const auto found = hub_->discover(msg::MarkerCommand, hub::Service::Role::Accepts);
            if (found.empty()) {
                throw std::runtime_error("no module on the hub drives a marker board");
            }
            activeTarget_ = QString::fromStdString(found.front().name);
        } else {
            const auto modules = hub_->listModules();
            const bool present = std::any_of(modules.begin(), modules.end(), [&](const auto& m) {
                return m.name == activeTarget_.toStdString();
            });
            if (!present) {
                throw std::runtime_error("\"" + activeTarget_.toStdString() +
                                         "\" is not on the hub (is rosad running?)");
            }
        }
        hub_->subscribe({msg::MarkerState, marker::kBoardState, activeTarget_.toStdString()});
    } catch (const std::exception& error) {
        fail(QString("Cannot reach the board through the hub at %1:%2: %3")
                 .arg(hubHost_)
                 .arg(hubPort_)
                 .arg(QString::fromStdString(error.what())));
        return false;
    }
    hubNotifier_ = std::make_unique<QSocketNotifier>(hub_->eventFd(), QSocketNotifier::Read);
    connect(hubNotifier_.get(), &QSocketNotifier::activated, this, [this] { drainHub(); });
    boardReachable_ = false;  // until rosad says so
    return true;
}

void MarkerController::disconnectBoard() {
    const bool was = connected_;
    connected_ = false;
    freshnessTimer_.stop();
    fresh_.reset();
    wasStale_ = false;
    boardProblem_.clear();
    hubNotifier_.reset();
    if (hub_) {
        hub_->close();
        hub_.reset();
    }
    worker_.reset();
    boardReachable_ = false;
    boardPort_.clear();
    pending_ = 0;
    ledRequests_.clear();
    brightnessInFlight_ = {};
    brightnessWaiting_ = {};
    if (was) {
        emit connectionChanged(false);
        emit stateChanged();
    }
}

void MarkerController::submit(marker::BoardRequest request) {
    if (!connected_) {
        fail("Not connected: connect to the board first");
        return;
    }
    request.id = nextId_++;
    if (request.kind == marker::BoardRequest::Kind::Set && request.brightness) {
        brightnessInFlight_[index(request.led)] = request.id;
    }
    ++pending_;
    if (request.kind == marker::BoardRequest::Kind::Set) {
        ledRequests_[request.id] = request.led;
    }
    if (worker_) {
        worker_->submit(request);
        return;
    }
    const hub::SendStatus status = hub_->send(
        activeTarget_.toStdString(), msg::MarkerCommand,
        request.kind == marker::BoardRequest::Kind::Set ? marker::kSetLed : marker::kQueryBoard,
        hub::Message::bytes(marker::encodeBoardRequest(request)));
    if (status != hub::SendStatus::Queued) {
        --pending_;
        ledRequests_.erase(request.id);
        if (request.kind == marker::BoardRequest::Kind::Set && request.brightness) {
            brightnessInFlight_[index(request.led)].reset();
        }
        fail(QString("The command did not reach %1: %2")
                 .arg(activeTarget_, QString(hub::toString(status))));
    }
}

bool MarkerController::ledPending(Led led) const {
    return std::any_of(ledRequests_.begin(), ledRequests_.end(),
                       [led](const auto& entry) { return entry.second == led; }) ||
           brightnessWaiting_[index(led)].has_value();
}

void MarkerController::setLedOn(Led led, bool on) {
    marker::BoardRequest request;
    request.kind = marker::BoardRequest::Kind::Set;
    request.led = led;
    request.on = on;
    submit(request);
}

void MarkerController::setBrightness(Led led, int level) {
    if (level < marker::kMinBrightness || level > marker::kMaxBrightness) {
        fail(QString("Brightness %1 is out of range 0..255").arg(level));
        return;
    }
    if (brightnessInFlight_[index(led)]) {
        brightnessWaiting_[index(led)] = level;
        return;
    }
    marker::BoardRequest request;
    request.kind = marker::BoardRequest::Kind::Set;
    request.led = led;
    request.brightness = level;
    submit(request);
}

void MarkerController::refresh() {
    marker::BoardRequest request;
    request.kind = marker::BoardRequest::Kind::Query;
    submit(request);
}

void MarkerController::handleEvent(const marker::BoardEvent& event) {
    if (event.kind == marker::BoardEvent::Kind::Result) {
        if (pending_ > 0) {
            --pending_;
        }
        ledRequests_.erase(event.id);
        for (Led led : rosa::kAllLeds) {
            if (brightnessInFlight_[index(led)] == event.id) {
                brightnessInFlight_[index(led)].reset();
                if (const std::optional<int> waiting = brightnessWaiting_[index(led)]) {
                    brightnessWaiting_[index(led)].reset();
                    setBrightness(led, *waiting);
                }
            }
        }
        if (!event.ok) {
            fail(QString::fromStdString(event.error));
        }
    }
    fresh_.touch();
    wasStale_ = false;
    if (boardReachable_ && !event.boardOk) {
        // The reason belongs in the window, not only on stderr.
        fail(QString("The board on %1 is lost: %2")
                 .arg(QString::fromStdString(event.port), QString::fromStdString(event.error)));
    }
    boardReachable_ = event.boardOk;
    boardProblem_ = event.boardOk ? QString() : QString::fromStdString(event.error);
    boardPort_ = QString::fromStdString(event.port);
    if (event.boardOk) {
        state_ = event.leds;
    }
    emit stateChanged();
}

void MarkerController::drainWorker() {
    if (!worker_) {
        return;
    }
    for (const marker::BoardEvent& event : worker_->takeEvents()) {
        handleEvent(event);
    }
}

void MarkerController::drainHub() {
    if (!hub_) {
        return;
    }
    hub_->clearEvents();
    hub::Filter filter;
    filter.major = msg::MarkerState;
    while (const std::optional<hub::Message> message = hub_->tryReceive(filter)) {
        try {
            handleEvent(marker::parseBoardEvent(message->minor, message->payloadText()));
        } catch (const std::exception& error) {
            fail(QString("A malformed state message from %1: %2")
                     .arg(QString::fromStdString(message->senderName),
                          QString::fromStdString(error.what())));
        }
    }
}

}  // namespace rosa::marker_control
