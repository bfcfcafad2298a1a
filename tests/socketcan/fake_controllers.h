#pragma once
// The rover's two AVR128 track controllers (docs/can-frames.md) played on the far end of a
// bus: one `struct can_frame` per record, on one end of a socketpair(AF_UNIX,
// SOCK_SEQPACKET) or on a raw CAN socket bound to a vcan interface. A thread answers every
// speed command with the node's status (cumulative encoder counts advanced by one command
// period at the commanded speed, the measured speed, the flags and the echoed sequence),
// the way the firmware's 10 ms status would follow the PC's 20 ms commands.

#include <linux/can.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "rosa/mobility/can_frames.h"

namespace rosa::testing {

namespace can = mobility::can;

class FakeMotorControllers {
  public:
    static constexpr double kCountsPerMm = 20.0;
    static constexpr double kCommandPeriod_s = 0.020;

    struct Received {
        can::Frame frame;
        can::Decoded decoded;
    };

    // Takes `busFd`, the controllers' end of the bus (closed by the destructor).
    explicit FakeMotorControllers(int busFd) : fd_(busFd), stopFd_(eventfd(0, EFD_CLOEXEC)) {
        if (fd_ < 0 || stopFd_ < 0)
            throw std::runtime_error("fake motor controllers: no bus");
        thread_ = std::thread([this] { serve(); });
    }
    ~FakeMotorControllers() {
        const std::uint64_t one = 1;
        (void)!::write(stopFd_, &one, sizeof one);
        thread_.join();
        closeBus();
        ::close(stopFd_);
    }
    FakeMotorControllers(const FakeMotorControllers&) = delete;
    FakeMotorControllers& operator=(const FakeMotorControllers&) = delete;

    // A silent bus: the controllers stop answering (they still take the commands).
    void setSilent(bool silent) {
        std::lock_guard lock(mutex_);
        silent_ = silent;
    }
    void setCounts(can::Node node, std::int32_t counts) {
        std::lock_guard lock(mutex_);
        nodeOf(node).counts = counts;
    }
    void setFlags(can::Node node, std::uint8_t flags) {
        std::lock_guard lock(mutex_);
        nodeOf(node).extraFlags = flags;
    }
    // A status now, unasked (the firmware's periodic one).
    void sendStatus(can::Node node) {
        std::lock_guard lock(mutex_);
        reply(node);
    }
    // Any record at all, for the malformed cases.
    void sendRecord(const void* bytes, std::size_t size) {
        std::lock_guard lock(mutex_);
        if (::send(fd_, bytes, size, MSG_NOSIGNAL) != static_cast<ssize_t>(size))
            throw std::runtime_error("fake motor controllers: send failed");
    }
    void sendFrame(std::uint32_t rawId, std::uint8_t dlc, std::vector<std::uint8_t> data) {
        can_frame raw{};
        raw.can_id = rawId;
        raw.can_dlc = dlc;
        std::memcpy(raw.data, data.data(), std::min<std::size_t>(data.size(), 8));
        sendRecord(&raw, sizeof raw);
    }
    // The far end goes away (unplugged adapter, peer process gone).
    void closeBus() {
        std::lock_guard lock(mutex_);
        if (fd_ >= 0) {
            // shutdown() first: a close() alone would not release a socket that the
            // serving thread is inside poll() on, and the drive would see no end.
            ::shutdown(fd_, SHUT_RDWR);
            ::close(fd_);
            fd_ = -1;
        }
    }

    std::vector<Received> received() const {
        std::lock_guard lock(mutex_);
        return received_;
    }
    std::int32_t counts(can::Node node) {
        std::lock_guard lock(mutex_);
        return nodeOf(node).counts;
    }
    // Waits until `condition(received())` holds, at most `timeout`.
    bool waitFor(const std::function<bool(const std::vector<Received>&)>& condition,
                 std::chrono::milliseconds timeout = std::chrono::seconds(5)) const {
        std::unique_lock lock(mutex_);
        return changed_.wait_for(lock, timeout, [&] { return condition(received_); });
    }

  private:
    struct NodeState {
        std::int32_t counts = 0;
        double speed_mm_s = 0;
        bool enabled = false;
        std::uint8_t sequence = 0;
        std::uint8_t extraFlags = 0;
    };
    NodeState& nodeOf(can::Node node) { return node == can::Node::Left ? left_ : right_; }

    void reply(can::Node node) {
        NodeState& n = nodeOf(node);
        can::MotorStatus status{
            node, n.counts, n.speed_mm_s,
            static_cast<std::uint8_t>((n.enabled ? can::kStatusEnabled : 0) | n.extraFlags),
            n.sequence};
        const can::Frame frame = can::encode(status);
        can_frame raw{};
        raw.can_id = frame.id;
        raw.can_dlc = frame.dlc;
        std::memcpy(raw.data, frame.data.data(), frame.dlc);
        (void)::send(fd_, &raw, sizeof raw, MSG_NOSIGNAL);
    }

    void take(const can::Frame& frame) {
        can::Decoded decoded;
        try {
            decoded = can::decode(frame);
        } catch (const can::FrameError&) {
            return;  // the firmware ignores what it cannot read
        }
        if (const auto* command = std::get_if<can::SpeedCommand>(&decoded)) {
            NodeState& n = nodeOf(command->node);
            n.enabled = command->enable;
            n.speed_mm_s = command->enable ? command->speed_mm_s : 0.0;
            n.sequence = command->sequence;
            // Wrapping int32 arithmetic, as the firmware's counter.
            n.counts = static_cast<std::int32_t>(
                static_cast<std::uint32_t>(n.counts) +
                static_cast<std::uint32_t>(static_cast<std::int32_t>(
                    std::lround(n.speed_mm_s * kCountsPerMm * kCommandPeriod_s))));
            if (!silent_)
                reply(command->node);
        } else if (std::get_if<can::EmergencyStop>(&decoded)) {
            for (NodeState* n : {&left_, &right_}) {
                n->enabled = false;
                n->speed_mm_s = 0;
            }
        }
        received_.push_back({frame, decoded});
        changed_.notify_all();
    }

    void serve() {
        bool hungUp = false;
        while (true) {
            int fd;
            {
                std::lock_guard lock(mutex_);
                fd = fd_;
            }
            pollfd fds[2] = {{stopFd_, POLLIN, 0}, {fd, POLLIN, 0}};
            if (::poll(fds, fd >= 0 && !hungUp ? 2 : 1, -1) < 0 || (fds[0].revents & POLLIN))
                return;
            if (!(fds[1].revents & POLLIN)) {
                hungUp = (fds[1].revents & (POLLHUP | POLLERR | POLLNVAL)) != 0;
                continue;  // the drive's end is gone: wait for the stop alone
            }
            can_frame raw{};
            std::lock_guard lock(mutex_);
            if (fd_ < 0 || ::recv(fd_, &raw, sizeof raw, MSG_DONTWAIT) != sizeof raw)
                continue;
            can::Frame frame;
            frame.id = raw.can_id & CAN_SFF_MASK;
            frame.dlc = raw.can_dlc;
            std::memcpy(frame.data.data(), raw.data, std::min<std::size_t>(raw.can_dlc, 8));
            take(frame);
        }
    }

    int fd_;
    int stopFd_;
    mutable std::mutex mutex_;
    mutable std::condition_variable changed_;
    NodeState left_, right_;
    bool silent_ = false;
    std::vector<Received> received_;
    std::thread thread_;
};

}  // namespace rosa::testing
