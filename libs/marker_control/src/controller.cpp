#include "rosa/marker_control/controller.h"

#include <QStringList>

#include <algorithm>

#include "rosa/marker_client/hub_link.h"
#include "rosa/marker_client/serial_link.h"

namespace rosa::marker_control {

namespace {
std::size_t index(Led led) {
    return static_cast<std::size_t>(led);
}
QString text(const std::string& s) {
    return QString::fromStdString(s);
}
}  // namespace

MarkerController::MarkerController(QObject* parent, const Clock* clock)
    : QObject(parent),
      clock_(clock ? clock : &SteadyClock::instance()),
      fresh_(*clock_, std::chrono::seconds(1)) {  // replaced by the link's period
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
    if (const auto age = staleAge()) {
        QString who = text(link_->answerer());  // "the board" (serial), "rosad" (hub)
        if (who.startsWith("the "))
            who[0] = 'T';
        return QString("%1 not responding: no board state for %2").arg(who, text(formatAge(*age)));
    }
    if (!boardReachable_)
        return "Connected to " + location() + " — board not reachable" +
               (boardProblem_.isEmpty() ? QString() : ": " + boardProblem_);
    return "Connected to " + location();
}

void MarkerController::checkFreshness() {
    const bool stale = staleAge().has_value();
    if (stale && !wasStale_)
        fail(text(link_->silenceHint()) + " The LEDs shown are the last known.");
    wasStale_ = stale;
    noteResponding();
    if (stale)
        emit stateChanged();
}

void MarkerController::noteResponding() {
    const bool now = responding();
    if (now && !wasResponding_ && !lastError_.isEmpty()) {
        // Recovered: what went wrong before (lost, not responding) is no longer true.
        lastError_.clear();
        emit errorCleared();
    }
    wasResponding_ = now;
}

QString MarkerController::hint() const {
    if (!responding())
        return {};
    QStringList dark;
    for (Led led : {Led::Front, Led::Middle, Led::Rear}) {
        const LedState s = state_[led];
        if (s.on && s.brightness == 0) {
            QString name = text(std::string(rosa::ledName(led)));
            dark << name.left(1).toUpper() + name.mid(1);
        }
    }
    if (dark.isEmpty())
        return {};
    return QString("%1 %2 on at brightness 0: %3 no light; raise the brightness to see it")
        .arg(dark.join(dark.size() == 2 ? " and " : ", "), dark.size() == 1 ? "is" : "are",
             dark.size() == 1 ? "it gives" : "they give");
}

void MarkerController::allOff() {
    for (Led led : rosa::kAllLeds)
        setLedOn(led, false);
}

MarkerController::~MarkerController() {
    disconnectBoard();
}

QString MarkerController::location() const {
    return connected_ ? text(link_->location()) : QString();
}

void MarkerController::fail(const QString& message) {
    lastError_ = message;
    emit errorOccurred(message);
}

std::unique_ptr<marker_client::MarkerLink> MarkerController::makeLink() const {
    if (mode_ == Mode::Serial) {
        marker_client::SerialLinkOptions options;
        options.port = port_.toStdString();
        options.baud = baud_;
        return std::make_unique<marker_client::SerialMarkerLink>(options);
    }
    marker_client::HubLinkOptions options;
    // Out of range is refused by the link (port 0), with the link's words.
    options.hub = {hubHost_.toStdString(),
                   static_cast<std::uint16_t>(hubPort_ >= 1 && hubPort_ <= 65535 ? hubPort_ : 0)};
    options.secretFile = secretFile_.toStdString();
    options.moduleName = moduleName_.toStdString();
    options.rover = target_.toStdString();
    return std::make_unique<marker_client::HubMarkerLink>(options);
}

bool MarkerController::connectBoard() {
    return connectLink(makeLink());
}

bool MarkerController::connectLink(std::unique_ptr<marker_client::MarkerLink> link) {
    disconnectBoard();
    lastError_.clear();
    try {
        link->open();
    } catch (const std::exception& error) {
        fail(text(error.what()));
        return false;
    }
    link_ = std::move(link);
    connected_ = true;
    if (store_)
        save(*store_);
    // The link's state must come within its period, or it is shown as not responding.
    fresh_ = Freshness(*clock_, link_->statePeriod());
    fresh_.touch();
    freshnessTimer_.start();
    notifier_ = std::make_unique<QSocketNotifier>(link_->eventFd(), QSocketNotifier::Read);
    connect(notifier_.get(), &QSocketNotifier::activated, this, [this] { drain(); });
    drain();  // what the link learnt while opening (the serial board's first state)
    emit connectionChanged(true);
    emit stateChanged();
    return true;
}

void MarkerController::disconnectBoard() {
    const bool was = connected_;
    connected_ = false;
    freshnessTimer_.stop();
    fresh_.reset();
    wasStale_ = false;
    wasResponding_ = false;
    boardProblem_.clear();
    notifier_.reset();
    link_.reset();  // closes it
    boardReachable_ = false;
    pending_.clear();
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
    const bool set = request.kind == marker::BoardRequest::Kind::Set;
    const bool level = set && request.brightness.has_value();
    const std::uint64_t id = link_->submit(request);
    pending_[id] = set ? std::optional<Led>(request.led) : std::nullopt;
    if (level)
        brightnessInFlight_[index(request.led)] = id;
}

bool MarkerController::ledPending(Led led) const {
    return std::any_of(pending_.begin(), pending_.end(),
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
        pending_.erase(event.id);
        for (Led led : rosa::kAllLeds) {
            if (brightnessInFlight_[index(led)] == event.id) {
                brightnessInFlight_[index(led)].reset();
                if (const std::optional<int> waiting = brightnessWaiting_[index(led)]) {
                    brightnessWaiting_[index(led)].reset();
                    setBrightness(led, *waiting);
                }
            }
        }
        if (!event.ok)
            fail(text(event.error));
        if (!event.ok && event.port.empty()) {
            // Refused before it reached the board (not sent, the hub did not take it): it
            // says nothing about the board.
            emit stateChanged();
            return;
        }
    }
    fresh_.touch();
    wasStale_ = false;
    if (boardReachable_ && !event.boardOk) {
        // The reason belongs in the window, not only on stderr.
        fail(QString("The board on %1 is lost: %2").arg(text(event.port), text(event.error)));
    }
    boardReachable_ = event.boardOk;
    boardProblem_ = event.boardOk ? QString() : text(event.error);
    if (event.boardOk)
        state_ = event.leds;
    noteResponding();
    emit stateChanged();
}

void MarkerController::drain() {
    if (!link_)
        return;
    marker_client::LinkNews news = link_->takeNews();
    for (const std::string& problem : news.problems)
        fail(text(problem));
    for (const marker::BoardEvent& event : news.events) {
        if (!link_)
            return;  // a handler disconnected
        handleEvent(event);
    }
}

}  // namespace rosa::marker_control
