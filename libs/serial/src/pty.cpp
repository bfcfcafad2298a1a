#include "rosa/serial/pty.h"

#include <fcntl.h>
#include <stdlib.h>  // posix_openpt, grantpt, unlockpt, ptsname_r
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "fd_stream.h"

namespace rosa::serial {

namespace fs = std::filesystem;

struct PtyPair::Impl {
    std::string slavePath;
    std::optional<fs::path> link;
    std::unique_ptr<detail::FdStream> master;
};

PtyPair::PtyPair(std::optional<fs::path> link) : impl_(std::make_unique<Impl>()) {
    const int fd = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        throw OpenError(std::string("cannot create a pseudo-terminal: ") + std::strerror(errno));
    char name[128] = {};
    if (grantpt(fd) != 0 || unlockpt(fd) != 0 || ptsname_r(fd, name, sizeof name) != 0) {
        const std::string why = std::strerror(errno);
        ::close(fd);
        throw OpenError("cannot set up the pseudo-terminal: " + why);
    }
    impl_->slavePath = name;
    impl_->master =
        std::make_unique<detail::FdStream>(fd, "pty master of " + impl_->slavePath, true);

    // Raw mode and no echo on the slave until a driver configures it itself: otherwise the
    // line discipline would echo the simulator's replies back to it.
    const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave < 0)
        throw OpenError(impl_->slavePath + ": cannot open the slave (" + std::strerror(errno) +
                        ")");
    try {
        detail::configureTermios(slave, impl_->slavePath, SerialSettings{});
    } catch (...) {
        ::close(slave);
        throw;
    }
    ::close(slave);

    if (link) {
        std::error_code ec;
        const auto status = fs::symlink_status(*link, ec);
        if (fs::exists(status)) {
            if (!fs::is_symlink(status)) {
                throw OpenError(link->string() +
                                ": exists and is not a symbolic link; not replacing it");
            }
            fs::remove(*link, ec);
            if (ec)
                throw OpenError(link->string() + ": cannot remove the old link (" + ec.message() +
                                ")");
        }
        fs::create_symlink(impl_->slavePath, *link, ec);
        if (ec)
            throw OpenError(link->string() + ": cannot create the link (" + ec.message() + ")");
        impl_->link = link;
    }
}

PtyPair::~PtyPair() {
    if (impl_->link) {
        std::error_code ec;
        // Only our own link: another simulator may have taken the name since.
        if (fs::is_symlink(*impl_->link, ec) &&
            fs::read_symlink(*impl_->link, ec) == impl_->slavePath) {
            fs::remove(*impl_->link, ec);
        }
    }
}

const std::string& PtyPair::slavePath() const {
    return impl_->slavePath;
}

std::string PtyPair::devicePath() const {
    return impl_->link ? impl_->link->string() : impl_->slavePath;
}

ByteStream& PtyPair::master() {
    return *impl_->master;
}

}  // namespace rosa::serial
