#include "socket_util.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace rosa::hub::detail {

namespace {

std::unique_ptr<addrinfo, decltype(&freeaddrinfo)> resolve(const Endpoint& endpoint, bool passive) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = passive ? AI_PASSIVE : 0;
    addrinfo* result = nullptr;
    const std::string port = std::to_string(endpoint.port);
    const int rc = getaddrinfo(endpoint.host.c_str(), port.c_str(), &hints, &result);
    if (rc != 0) {
        throw std::runtime_error("cannot resolve " + endpoint.toString() + ": " + gai_strerror(rc));
    }
    return {result, &freeaddrinfo};
}

}  // namespace

void setNonBlocking(int fd, bool on) {
    const int flags = fcntl(fd, F_GETFL, 0);
    fcntl(fd, F_SETFL, on ? (flags | O_NONBLOCK) : (flags & ~O_NONBLOCK));
}

void setNoDelay(int fd) {
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

int listenTcp(const Endpoint& endpoint) {
    auto info = resolve(endpoint, true);
    std::string lastError = "no address";
    for (addrinfo* a = info.get(); a != nullptr; a = a->ai_next) {
        const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            lastError = std::strerror(errno);
            continue;
        }
        int one = 1;
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (bind(fd, a->ai_addr, a->ai_addrlen) == 0 && listen(fd, 128) == 0) {
            setNonBlocking(fd, true);
            return fd;
        }
        lastError = std::strerror(errno);
        close(fd);
    }
    throw std::runtime_error("cannot listen on " + endpoint.toString() + ": " + lastError);
}

std::uint16_t boundPort(int fd) {
    sockaddr_storage address{};
    socklen_t length = sizeof address;
    getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
    if (address.ss_family == AF_INET6) {
        return ntohs(reinterpret_cast<sockaddr_in6*>(&address)->sin6_port);
    }
    return ntohs(reinterpret_cast<sockaddr_in*>(&address)->sin_port);
}

int connectTcp(const Endpoint& endpoint, Duration timeout) {
    auto info = resolve(endpoint, false);
    std::string lastError = "no address";
    for (addrinfo* a = info.get(); a != nullptr; a = a->ai_next) {
        const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            lastError = std::strerror(errno);
            continue;
        }
        setNonBlocking(fd, true);
        int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
        if (rc != 0 && errno == EINPROGRESS) {
            pollfd p{fd, POLLOUT, 0};
            const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count();
            rc = poll(&p, 1, static_cast<int>(ms));
            if (rc == 1) {
                int error = 0;
                socklen_t length = sizeof error;
                getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
                rc = error == 0 ? 0 : -1;
                errno = error;
            } else {
                rc = -1;
                errno = ETIMEDOUT;
            }
        }
        if (rc == 0) {
            setNonBlocking(fd, false);
            setNoDelay(fd);
            return fd;
        }
        lastError = std::strerror(errno);
        close(fd);
    }
    throw std::runtime_error("cannot connect to " + endpoint.toString() + ": " + lastError);
}

std::string peerName(int fd) {
    sockaddr_storage address{};
    socklen_t length = sizeof address;
    if (getpeername(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0)
        return "?";
    char host[INET6_ADDRSTRLEN] = {};
    std::uint16_t port = 0;
    if (address.ss_family == AF_INET6) {
        const auto* a6 = reinterpret_cast<sockaddr_in6*>(&address);
        inet_ntop(AF_INET6, &a6->sin6_addr, host, sizeof host);
        port = ntohs(a6->sin6_port);
        return "[" + std::string(host) + "]:" + std::to_string(port);
    }
    const auto* a4 = reinterpret_cast<sockaddr_in*>(&address);
    inet_ntop(AF_INET, &a4->sin_addr, host, sizeof host);
    port = ntohs(a4->sin_port);
    return std::string(host) + ":" + std::to_string(port);
}

void closeFd(int& fd) {
    if (fd >= 0) {
        ::close(fd);
        fd = -1;
    }
}

}  // namespace rosa::hub::detail
