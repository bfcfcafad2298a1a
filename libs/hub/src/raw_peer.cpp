#include "rosa/hub/raw_peer.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "socket_util.h"

namespace rosa::hub {

using namespace std::chrono_literals;

using namespace wire;

RawPeer::RawPeer(const Endpoint& hub, int receiveBuffer) {
    fd_ = detail::connectTcp(hub, 2s);
    if (receiveBuffer > 0) {
        setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receiveBuffer, sizeof receiveBuffer);
    }
}

RawPeer::~RawPeer() {
    close();
}

void RawPeer::close() {
    detail::closeFd(fd_);
}

void RawPeer::sendBytes(const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw std::runtime_error(std::string("raw peer write failed: ") + std::strerror(errno));
        }
        done += static_cast<std::size_t>(n);
    }
}

void RawPeer::sendFrame(FrameType type, const std::vector<std::uint8_t>& body) {
    sendBytes(encodeFrame(type, body));
}

std::optional<Frame> RawPeer::readFrame(Duration timeout) {
    const TimePoint deadline = SteadyClock::instance().now() + timeout;
    while (true) {
        if (auto frame = decoder_.next())
            return frame;
        const TimePoint t = SteadyClock::instance().now();
        if (t >= deadline)
            return std::nullopt;
        pollfd p{fd_, POLLIN, 0};
        const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - t).count();
        if (poll(&p, 1, static_cast<int>(ms) + 1) <= 0)
            continue;
        std::uint8_t buffer[65536];
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n <= 0)
            return std::nullopt;
        decoder_.feed(buffer, static_cast<std::size_t>(n));
    }
}

bool RawPeer::waitClosed(Duration timeout) {
    const TimePoint deadline = SteadyClock::instance().now() + timeout;
    while (true) {
        const TimePoint t = SteadyClock::instance().now();
        if (t >= deadline)
            return false;
        pollfd p{fd_, POLLIN, 0};
        const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - t).count();
        if (poll(&p, 1, static_cast<int>(ms) + 1) <= 0)
            continue;
        std::uint8_t buffer[65536];
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n <= 0)
            return true;
    }
}

bool RawPeer::authenticate(const std::string& secret,
                           std::vector<std::vector<std::uint8_t>>* sent) {
    ClientHandshake handshake(secret, randomArray<kNonceBytes>());
    const auto hello = handshake.hello();
    sendBytes(hello);
    if (sent)
        sent->push_back(hello);
    while (handshake.verdict() == ClientHandshake::Verdict::InProgress) {
        auto frame = readFrame(2s);
        if (!frame)
            return false;
        for (const auto& reply : handshake.onFrame(*frame)) {
            sendBytes(reply);
            if (sent)
                sent->push_back(reply);
        }
    }
    return handshake.verdict() == ClientHandshake::Verdict::Accepted;
}

ModuleId RawPeer::registerAs(const std::string& name, std::string* error, ModuleId reclaimId,
                             const std::string& tokenHex) {
    RegisterBody body;
    body.requestId = nextRequest_++;
    body.name = name;
    body.reclaimId = reclaimId;
    for (std::size_t i = 0; i < kTokenBytes && 2 * i + 1 < tokenHex.size(); ++i) {
        body.token[i] =
            static_cast<std::uint8_t>(std::stoi(tokenHex.substr(2 * i, 2), nullptr, 16));
    }
    sendFrame(FrameType::Register, encode(body));
    while (auto frame = readFrame(2s)) {
        if (frame->type == FrameType::Registered)
            return decodeRegistered(frame->body).id;
        if (frame->type == FrameType::Error) {
            if (error)
                *error = decodeError(frame->body).text;
            return kNoModule;
        }
    }
    if (error)
        *error = "no answer";
    return kNoModule;
}

bool RawPeer::subscribe(const Subscription& subscription) {
    const std::uint32_t id = nextRequest_++;
    sendFrame(FrameType::Subscribe, encode(SubscribeBody{id, subscription}));
    while (auto frame = readFrame(2s)) {
        if (frame->type == FrameType::Ack && decodeAck(frame->body).requestId == id)
            return true;
    }
    return false;
}

}  // namespace rosa::hub
