#pragma once
// The ground side's one link to the marker board (README.md): the same interface whether
// the board is on a serial port of this machine (SerialMarkerLink) or on the rover behind
// rosad's marker module and the hub (HubMarkerLink). Two ways to use it:
//  - blocking and cached (the tracker): setLed() returns once the board confirmed, and a
//    command the board already holds is not sent again (2400 baud: every byte counts);
//  - queued (Marker Control, an event loop): submit() never waits on the board; results
//    and the board's state come back from takeNews() when eventFd() is readable.
// No Qt. A link is driven from one thread (its owner's); the serial link's own worker
// thread only hands events over.

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rosa/core/clock.h"
#include "rosa/core/led.h"
#include "rosa/marker/messages.h"

namespace rosa::marker_client {

class LinkError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// What a link brought in since the last takeNews().
struct LinkNews {
    std::vector<marker::BoardEvent> events;  // results and state reports, oldest first
    std::vector<std::string> problems;       // what arrived but could not be read
};

class MarkerLink {
  public:
    MarkerLink();
    virtual ~MarkerLink();
    MarkerLink(const MarkerLink&) = delete;
    MarkerLink& operator=(const MarkerLink&) = delete;

    // ---- Blocking and cached ----
    // `brightness` < 0: keep the level. Returns once the board confirmed; LinkError with the
    // reason otherwise. An LED already as asked is not commanded again, and a level the
    // board already holds is not sent again (the board keeps an LED's level while it is off).
    void setLed(rosa::Led led, bool on, int brightness);
    void allOff();
    // Bytes this link put on the board's serial line so far, commands and their replies
    // (the board's own status polls, rosad's or the worker's, are not counted).
    std::uint64_t lineBytes() const { return lineBytes_; }
    std::uint64_t boardCommands() const { return boardCommands_; }
    // Forget what the board is believed to hold (after a reconnect, or another controller).
    void forget() { known_ = {}; }

    // ---- Queued ----
    // Connects: the serial link opens the port and checks that a marker board answers; the
    // hub link joins the hub and finds the module that drives the board. LinkError naming
    // what is wrong, and nothing stays open. Links with nothing to open do nothing.
    virtual void open() {}
    virtual void close() {}
    // Sends a request on its way without waiting for the board; its id is chosen here and
    // returned, and its Result comes in takeNews(). Not cached: what is submitted is sent
    // (the LED's cached state is forgotten until setLed() learns it again).
    std::uint64_t submit(marker::BoardRequest request);
    // Results and state reports since the last call. Call it when eventFd() is readable.
    LinkNews takeNews();
    // Readable (POLLIN) while takeNews() may have something for the caller (an epoll
    // descriptor over everything the link waits on).
    int eventFd() const { return epollFd_; }
    // Where the board is, for people: "/dev/ttyUSB0", "rosad on 127.0.0.1:5600 (board on
    // /dev/rosa-marker)".
    virtual std::string location() const { return "an in-process board"; }
    // Who answers for the board: "the board", "rosad".
    virtual std::string answerer() const { return "the board"; }
    // The board's state comes at least this often while all is well (its freshness period).
    virtual Duration statePeriod() const { return std::chrono::seconds(1); }
    // One sentence for when nothing came for longer than that: what to check.
    virtual std::string silenceHint() const { return "The board stopped answering."; }

  protected:
    // Carries out the change on the board and returns once it is confirmed: the level first
    // (when given), then on or off. LinkError otherwise.
    virtual void apply(rosa::Led led, bool on, std::optional<int> brightness) = 0;
    // Puts a submitted request (its id set) on its way. The default, for links that only
    // carry out blocking commands, refuses it with a failed Result.
    virtual void send(const marker::BoardRequest& request);
    // Moves what arrived from elsewhere (the hub's inbox) into `news`; the default: nothing.
    virtual void collect(LinkNews& news);
    // Queues an event for takeNews() and wakes the waiters; any thread. Beyond 1024
    // waiting events (nobody takes the news) the oldest are dropped.
    void post(marker::BoardEvent event);
    // The Result of request `id`, waited for up to `timeout` among the posted events; the
    // others stay queued for takeNews(). Empty on time-out.
    std::optional<marker::BoardEvent> awaitResult(std::uint64_t id, Duration timeout);
    std::uint64_t nextRequestId() { return nextId_++; }
    // The board request that carries out apply(led, on, brightness), with a fresh id.
    marker::BoardRequest setRequest(rosa::Led led, bool on, std::optional<int> brightness);
    // Makes eventFd() readable while `fd` is (the hub client's event descriptor).
    void watchFd(int fd);
    void unwatchFd(int fd);

  private:
    struct Known {
        std::optional<bool> on;
        std::optional<int> brightness;
    };
    void count(const marker::BoardRequest& request);

    std::array<Known, kLedCount> known_{};
    std::uint64_t lineBytes_ = 0;
    std::uint64_t boardCommands_ = 0;
    std::uint64_t nextId_ = 1;

    int wakeFd_ = -1;   // an eventfd: written by post(), read by takeNews()
    int epollFd_ = -1;  // wakeFd_ and what watchFd() added
    std::mutex mutex_;
    std::condition_variable posted_;
    std::deque<marker::BoardEvent> queue_;
};

}  // namespace rosa::marker_client
