#include "rosa/marker/worker.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "rosa/serial/byte_stream.h"

namespace rosa::marker {
namespace {
// The longest the thread sleeps without looking at the clock.
constexpr Duration kIdleWait = std::chrono::milliseconds(250);
}  // namespace

BoardWorker::BoardWorker(WorkerOptions options, Clock& clock, Opener opener)
    : options_(std::move(options)), clock_(clock), opener_(std::move(opener)) {
    if (!opener_) {
        opener_ = [this] {
            return MarkerBoard::open(options_.port, options_.baud, options_.driver);
        };
    }
    lastState_.port = options_.port;
    lastState_.error = "not opened yet";
    thread_ = std::thread([this] { run(); });
}

BoardWorker::~BoardWorker() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
}

void BoardWorker::submit(BoardRequest request) {
    {
        std::lock_guard lock(mutex_);
        requests_.push_back(std::move(request));
    }
    wake_.notify_all();
}

std::vector<BoardEvent> BoardWorker::takeEvents() {
    std::lock_guard lock(mutex_);
    std::vector<BoardEvent> events;
    events.swap(events_);
    return events;
}

BoardEvent BoardWorker::lastState() const {
    std::lock_guard lock(mutex_);
    return lastState_;
}

void BoardWorker::setNotify(std::function<void()> notify) {
    std::lock_guard lock(mutex_);
    notify_ = std::move(notify);
}

void BoardWorker::push(BoardEvent event) {
    std::function<void()> notify;
    {
        std::lock_guard lock(mutex_);
        if (event.kind == BoardEvent::Kind::State) {
            lastState_ = event;
        }
        events_.push_back(std::move(event));
        notify = notify_;
    }
    if (notify) {
        notify();
    }
}

void BoardWorker::pushState() {
    BoardEvent event;
    event.kind = BoardEvent::Kind::State;
    event.boardOk = board_ != nullptr;
    event.port = options_.port;
    event.leds = leds_;
    event.error = board_ ? std::string() : lastError_;
    push(std::move(event));
}

void BoardWorker::lose(const std::string& reason) {
    if (board_) {
        spdlog::warn("marker: board on {} lost: {}", options_.port, reason);
    }
    board_.reset();
    lastError_ = reason;
    nextOpen_ = clock_.now() + options_.reopenPeriod;
    pushState();
}

void BoardWorker::pollStatus() {
    nextStatus_ = clock_.now() + options_.statusPeriod;
    try {
        const BoardState now = board_->status();
        if (now != leds_ || options_.reportEveryStatus) {
            leds_ = now;
            pushState();
        }
    } catch (const std::exception& error) {
        lose(error.what());
    }
}

void BoardWorker::execute(const BoardRequest& request) {
    BoardEvent result;
    result.kind = BoardEvent::Kind::Result;
    result.id = request.id;
    result.requester = request.requester;
    result.port = options_.port;
    if (!board_) {
        result.ok = false;
        result.error = "the marker board on " + options_.port + " is not reachable: " + lastError_;
        push(std::move(result));
        return;
    }
    const BoardState before = leds_;
    try {
        if (request.kind == BoardRequest::Kind::Query) {
            leds_ = board_->status();
            nextStatus_ = clock_.now() + options_.statusPeriod;
        } else {
            if (request.brightness) {
                leds_[request.led] = board_->setBrightness(request.led, *request.brightness);
            }
            if (request.on) {
                leds_[request.led] =
                    *request.on ? board_->turnOn(request.led) : board_->turnOff(request.led);
            }
        }
        result.ok = true;
        result.boardOk = true;
        result.leds = leds_;
    } catch (const serial::LinkLostError& error) {
        result.ok = false;
        result.error = error.what();
        lose(error.what());
    } catch (const NoReply& error) {
        result.ok = false;
        result.error = error.what();
        lose(error.what());
    } catch (const std::exception& error) {  // BoardRefused, a bad level: the board is fine
        result.ok = false;
        result.error = error.what();
        result.boardOk = true;
        result.leds = leds_;
    }
    if (board_ && leds_ != before) {
        pushState();
    }
    push(std::move(result));
}

void BoardWorker::tryOpen() {
    try {
        board_ = opener_();
        const std::string identity = board_->identify();
        leds_ = board_->status();
        nextStatus_ = clock_.now() + options_.statusPeriod;
        spdlog::info("marker: {} answers on {}", identity, options_.port);
        lastError_.clear();
        pushState();
    } catch (const std::exception& error) {
        const bool changed = lastError_ != error.what();
        board_.reset();
        lastError_ = error.what();
        nextOpen_ = clock_.now() + options_.reopenPeriod;
        if (changed) {
            spdlog::warn("marker: cannot reach the board on {}: {}", options_.port, error.what());
            pushState();
        }
    }
}

void BoardWorker::run() {
    std::unique_lock lock(mutex_);
    while (!stop_) {
        lock.unlock();
        // Opening comes first, so that requests queued at start find the board.
        if (!board_ && clock_.now() >= nextOpen_) {
            tryOpen();
        }
        lock.lock();
        if (!requests_.empty()) {
            const BoardRequest request = std::move(requests_.front());
            requests_.pop_front();
            lock.unlock();
            execute(request);
            lock.lock();
            continue;
        }
        lock.unlock();
        if (board_ && clock_.now() >= nextStatus_) {
            pollStatus();
        }
        // Sleep until the next status poll or reopen (a request wakes it sooner), but
        // look at the clock at least every kIdleWait: it may be a scaled or manual one.
        const TimePoint next = board_ ? nextStatus_ : nextOpen_;
        const Duration untilNext = next - clock_.now();
        lock.lock();
        if (requests_.empty() && !stop_) {
            wake_.wait_for(lock, std::clamp<Duration>(untilNext, Duration(0), kIdleWait));
        }
    }
}

}  // namespace rosa::marker
