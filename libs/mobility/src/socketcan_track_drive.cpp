#include "rosa/mobility/socketcan_track_drive.h"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace rosa::mobility {
namespace {

std::string systemError(const std::string& what) {
    return what + ": " + std::strerror(errno);
}

}  // namespace

SocketCanTrackDrive::SocketCanTrackDrive(Clock& clock, SocketCanConfig config)
    : clock_(clock), config_(std::move(config)), opened_(clock.now()) {
    if (config_.interface.empty() || config_.interface.size() >= IFNAMSIZ)
        throw std::runtime_error("CAN interface name '" + config_.interface + "' is not valid");
    socket_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (socket_ < 0)
        throw std::runtime_error(systemError("cannot open a CAN socket"));
    ifreq request{};
    std::strncpy(request.ifr_name, config_.interface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(socket_, SIOCGIFINDEX, &request) < 0) {
        const std::string reason = systemError("CAN interface " + config_.interface);
        ::close(socket_);
        throw std::runtime_error(reason);
    }
    sockaddr_can address{};
    address.can_family = AF_CAN;
    address.can_ifindex = request.ifr_ifindex;
    if (::bind(socket_, reinterpret_cast<sockaddr*>(&address), sizeof address) < 0) {
        const std::string reason = systemError("cannot bind to CAN interface " + config_.interface);
        ::close(socket_);
        throw std::runtime_error(reason);
    }
    // Only the controllers' status frames.
    can_filter filter{};
    filter.can_id = can::kStatusBase;
    filter.can_mask = 0x7F0;
    ::setsockopt(socket_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter);
}

SocketCanTrackDrive::SocketCanTrackDrive(Clock& clock, SocketCanConfig config, int busFd)
    : clock_(clock), config_(std::move(config)), socket_(busFd), opened_(clock.now()) {
    if (socket_ < 0)
        throw std::invalid_argument("SocketCanTrackDrive: no bus (descriptor " +
                                    std::to_string(busFd) + ")");
    const int flags = ::fcntl(socket_, F_GETFL);
    if (flags < 0 || ::fcntl(socket_, F_SETFL, flags | O_NONBLOCK) < 0) {
        const std::string reason = systemError("CAN bus " + config_.interface);
        ::close(socket_);
        throw std::runtime_error(reason);
    }
}

SocketCanTrackDrive::~SocketCanTrackDrive() {
    try {
        send(can::encode(can::EmergencyStop{can::StopReason::Shutdown}));
    } catch (...) {
    }
    ::close(socket_);
}

void SocketCanTrackDrive::send(const can::Frame& frame) {
    can_frame raw{};
    raw.can_id = frame.id;
    raw.can_dlc = frame.dlc;
    std::memcpy(raw.data, frame.data.data(), frame.dlc);
    // MSG_NOSIGNAL: a bus whose far end is gone is a fault, not a SIGPIPE.
    if (::send(socket_, &raw, sizeof raw, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof raw))
        busFault_ = systemError("CAN write on " + config_.interface);
}

void SocketCanTrackDrive::setBeltSpeeds(TrackSpeeds belt) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++sequence_;
    send(can::encode(can::SpeedCommand{can::Node::Left, belt.left_mm_s, sequence_, true}));
    send(can::encode(can::SpeedCommand{can::Node::Right, belt.right_mm_s, sequence_, true}));
}

void SocketCanTrackDrive::stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++sequence_;
    send(can::encode(can::SpeedCommand{can::Node::Left, 0.0, sequence_, false}));
    send(can::encode(can::SpeedCommand{can::Node::Right, 0.0, sequence_, false}));
}

void SocketCanTrackDrive::malformed(const std::string& why) {
    ++malformedFrames_;
    lastMalformed_ = why;
}

void SocketCanTrackDrive::drain() {
    while (true) {
        can_frame raw{};
        // One record per read: a longer one is cut (MSG_TRUNC gives its real length).
        const ssize_t n = ::recv(socket_, &raw, sizeof raw, MSG_TRUNC | MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return;
            busFault_ = systemError("CAN read on " + config_.interface);
            return;
        }
        if (n == 0) {
            busFault_ = "CAN bus " + config_.interface + " closed";
            return;
        }
        if (n != static_cast<ssize_t>(sizeof raw)) {
            malformed("a record of " + std::to_string(n) + " bytes, not a CAN frame (" +
                      std::to_string(sizeof raw) + ")");
            continue;
        }
        if (raw.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) {
            malformed("an extended, remote or error frame");
            continue;
        }
        can::Frame frame;
        frame.id = raw.can_id & CAN_SFF_MASK;
        frame.dlc = raw.can_dlc;
        std::memcpy(frame.data.data(), raw.data, std::min<std::size_t>(raw.can_dlc, 8));
        can::Decoded decoded;
        try {
            decoded = can::decode(frame);
        } catch (const can::FrameError& e) {
            malformed(can::toString(frame) + ": " + e.what());
            continue;
        }
        // The PC's own commands (seen on a bus without a filter) are not news.
        const auto* status = std::get_if<can::MotorStatus>(&decoded);
        if (!status)
            continue;
        Track& track = status->node == can::Node::Left ? left_ : right_;
        if (track.lastRaw) {
            // Unwrap the 32-bit counter: the difference is taken modulo 2^32.
            const auto delta =
                static_cast<std::int32_t>(static_cast<std::uint32_t>(status->encoder_counts) -
                                          static_cast<std::uint32_t>(*track.lastRaw));
            track.counts += delta;
        }
        track.lastRaw = status->encoder_counts;
        track.flags = status->flags;
        track.lastStatus = clock_.now();
        busFault_.clear();
    }
}

EncoderReading SocketCanTrackDrive::readEncoders() {
    std::lock_guard<std::mutex> lock(mutex_);
    drain();
    return {left_.counts, right_.counts, clock_.now()};
}

std::string SocketCanTrackDrive::fault() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!busFault_.empty())
        return busFault_;
    const TimePoint now = clock_.now();
    for (const auto* track : {&left_, &right_}) {
        const char* side = track == &left_ ? "left" : "right";
        if (now - std::max(track->lastStatus, opened_) > config_.status_timeout)
            return std::string("no status from the ") + side + " motor controller";
        if (track->flags & can::kStatusOverCurrent)
            return std::string(side) + " motor controller reports over-current";
        if (track->flags & can::kStatusEncoderFault)
            return std::string(side) + " motor controller reports an encoder fault";
    }
    return {};
}

std::uint64_t SocketCanTrackDrive::malformedFrames() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return malformedFrames_;
}

std::string SocketCanTrackDrive::lastMalformedFrame() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lastMalformed_;
}

TrackDriveInfo SocketCanTrackDrive::info() const {
    return {config_.counts_per_mm, config_.max_belt_speed_mm_s,
            "SocketCAN motor controllers on " + config_.interface};
}

}  // namespace rosa::mobility
