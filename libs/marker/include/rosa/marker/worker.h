#pragma once
// The marker board on its own thread: at 2400 baud a command takes 60-90 ms, so whoever
// owns the board (the rosad marker module, Marker Control's direct mode) queues requests
// here and collects the results from its own loop without ever blocking on the line.
// The worker (re)opens the port when the board is unreachable and asks the board for its
// status every `statusPeriod`, so a board that was power-cycled or unplugged shows.

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "rosa/core/clock.h"
#include "rosa/marker/driver.h"
#include "rosa/marker/messages.h"

namespace rosa::marker {

struct WorkerOptions {
    std::string port;  // for messages and events
    int baud = kBaud;
    DriverOptions driver;
    Duration statusPeriod = std::chrono::seconds(1);
    Duration reopenPeriod = std::chrono::seconds(1);
    // Report the state after every status poll, changed or not: an owner that judges the
    // board's freshness by its reports (Marker Control's serial link) sees it alive.
    bool reportEveryStatus = false;
};

class BoardWorker {
  public:
    // Opens the board; throws (serial::OpenError, ...) when it cannot. The default opens
    // options.port at options.baud.
    using Opener = std::function<std::unique_ptr<MarkerBoard>()>;

    BoardWorker(WorkerOptions options, Clock& clock, Opener opener = {});
    ~BoardWorker();  // stops the thread (the board keeps its LEDs as they are)
    BoardWorker(const BoardWorker&) = delete;
    BoardWorker& operator=(const BoardWorker&) = delete;

    void submit(BoardRequest request);
    // Results and state changes since the last call, oldest first.
    std::vector<BoardEvent> takeEvents();
    // The latest known state (boardOk false until the board first answers).
    BoardEvent lastState() const;
    // Called on the worker thread whenever an event was queued (e.g. to wake a loop).
    void setNotify(std::function<void()> notify);

  private:
    void run();
    void tryOpen();
    void execute(const BoardRequest& request);
    void pollStatus();
    void lose(const std::string& reason);
    void pushState();
    void push(BoardEvent event);

    WorkerOptions options_;
    Clock& clock_;
    Opener opener_;
    std::unique_ptr<MarkerBoard> board_;
    BoardState leds_;
    TimePoint nextStatus_{};
    TimePoint nextOpen_{};
    std::string lastError_;

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<BoardRequest> requests_;
    std::vector<BoardEvent> events_;
    BoardEvent lastState_;
    std::function<void()> notify_;
    bool stop_ = false;
    std::thread thread_;
};

}  // namespace rosa::marker
