#include "fd_stream.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace rosa::serial::detail {

namespace {

std::string errnoText() {
    return std::strerror(errno);
}

speed_t toSpeed(int baud) {
    switch (baud) {
        case 1200:
            return B1200;
        case 2400:
            return B2400;
        case 4800:
            return B4800;
        case 9600:
            return B9600;
        case 19200:
            return B19200;
        case 38400:
            return B38400;
        case 57600:
            return B57600;
        case 115200:
            return B115200;
        default:
            return B0;
    }
}

}  // namespace

void configureTermios(int fd, const std::string& path, const SerialSettings& settings) {
    termios tio{};
    if (tcgetattr(fd, &tio) != 0) {
        throw OpenError(path + ": not a terminal device (" + errnoText() + ")");
    }
    cfmakeraw(&tio);
    const speed_t speed = toSpeed(settings.baud);
    if (speed == B0) {
        throw OpenError(path + ": unsupported baud rate " + std::to_string(settings.baud));
    }
    cfsetispeed(&tio, speed);
    cfsetospeed(&tio, speed);
    tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
    switch (settings.dataBits) {
        case 5:
            tio.c_cflag |= CS5;
            break;
        case 6:
            tio.c_cflag |= CS6;
            break;
        case 7:
            tio.c_cflag |= CS7;
            break;
        case 8:
            tio.c_cflag |= CS8;
            break;
        default:
            throw OpenError(path + ": unsupported data bits " + std::to_string(settings.dataBits));
    }
    if (settings.parity != Parity::None) {
        tio.c_cflag |= PARENB;
        if (settings.parity == Parity::Odd)
            tio.c_cflag |= PARODD;
    }
    if (settings.stopBits == 2)
        tio.c_cflag |= CSTOPB;
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
    if (settings.flow == FlowControl::RtsCts)
        tio.c_cflag |= CRTSCTS;
    if (settings.flow == FlowControl::XonXoff)
        tio.c_iflag |= IXON | IXOFF;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    if (tcsetattr(fd, TCSANOW, &tio) != 0) {
        throw OpenError(path + ": cannot configure the port (" + errnoText() + ")");
    }
}

std::unique_ptr<ByteStream> openTermios(const std::string& path, const std::string& shown,
                                        const SerialSettings& settings) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        throw OpenError(shown + ": cannot open (" + errnoText() + ")");
    }
    try {
        configureTermios(fd, shown, settings);
    } catch (...) {
        ::close(fd);
        throw;
    }
    tcflush(fd, TCIOFLUSH);
    return std::make_unique<FdStream>(fd, shown + " (" + settings.toString() + ")", false);
}

FdStream::FdStream(int fd, std::string description, bool isPtyMaster)
    : fd_(fd), description_(std::move(description)), isPtyMaster_(isPtyMaster) {}

FdStream::~FdStream() {
    ::close(fd_);
}

void FdStream::write(std::string_view bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
        if (n > 0) {
            done += static_cast<std::size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            pollfd p{fd_, POLLOUT, 0};
            const int r = ::poll(&p, 1, 1000);
            if (r == 0 && isPtyMaster_)
                return;  // nobody reads the slave: the bytes are lost
            if (r > 0 && (p.revents & (POLLERR | POLLNVAL)) != 0 && !isPtyMaster_) {
                throw LinkLostError(description_ + ": link lost while writing");
            }
            continue;
        }
        if (isPtyMaster_ && n < 0 && errno == EIO)
            return;  // no slave open: talking to nobody
        throw LinkLostError(description_ + ": link lost while writing (" + errnoText() + ")");
    }
}

std::string FdStream::read(std::size_t maxBytes, std::chrono::milliseconds timeout) {
    using namespace std::chrono;
    const auto deadline = steady_clock::now() + timeout;
    std::string out(maxBytes, '\0');
    for (;;) {
        const auto left = duration_cast<milliseconds>(deadline - steady_clock::now());
        const int waitMs = static_cast<int>(std::max<milliseconds::rep>(0, left.count()));
        pollfd p{fd_, POLLIN, 0};
        const int r = ::poll(&p, 1, waitMs);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            throw LinkLostError(description_ + ": poll failed (" + errnoText() + ")");
        }
        if (r == 0)
            return {};
        if ((p.revents & POLLIN) != 0 || (p.revents & (POLLHUP | POLLERR)) != 0) {
            const ssize_t n = ::read(fd_, out.data(), maxBytes);
            if (n > 0) {
                out.resize(static_cast<std::size_t>(n));
                return out;
            }
            if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK))
                continue;
            if (isPtyMaster_ && (n == 0 || errno == EIO)) {
                // No slave open (Linux gives EIO and POLLHUP): wait in small steps, so a
                // driver that opens the slave is served promptly.
                if (steady_clock::now() >= deadline)
                    return {};
                std::this_thread::sleep_for(std::min<milliseconds>(milliseconds(10), left));
                if (steady_clock::now() >= deadline)
                    return {};
                continue;
            }
            if (n == 0)
                throw LinkLostError(description_ + ": link lost (end of file)");
            throw LinkLostError(description_ + ": link lost (" + errnoText() + ")");
        }
        if ((p.revents & POLLNVAL) != 0)
            throw LinkLostError(description_ + ": descriptor closed");
    }
}

void FdStream::discardInput() {
    tcflush(fd_, TCIFLUSH);
    // A pty master may not flush through tcflush: read what is there.
    char buf[256];
    for (;;) {
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        if (n <= 0)
            break;
    }
}

}  // namespace rosa::serial::detail
