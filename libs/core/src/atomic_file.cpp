#include "rosa/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace rosa {
namespace {

std::runtime_error systemError(const std::string& what, const std::filesystem::path& path) {
    return std::runtime_error(what + " " + path.string() + ": " + std::strerror(errno));
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& target, std::string_view bytes,
                         Overwrite policy) {
    writeFileAtomically(target, bytes, policy, ".");
}

void writeFileAtomically(const std::filesystem::path& target, std::string_view bytes,
                         Overwrite policy, std::string_view tempPrefix) {
    const auto dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    std::string tmpl =
        (dir / (std::string(tempPrefix) + target.filename().string() + ".XXXXXX")).string();
    const int fd = ::mkstemp(tmpl.data());
    if (fd < 0) {
        throw systemError("cannot create a temporary file for", target);
    }
    const std::filesystem::path tmp(tmpl);
    auto fail = [&](const std::string& what) {
        const auto err = systemError(what, target);
        ::close(fd);
        ::unlink(tmp.c_str());
        return err;
    };
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw fail("cannot write");
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
        throw fail("cannot flush");
    }
    ::close(fd);

    if (policy == Overwrite::Replace) {
        if (::rename(tmp.c_str(), target.c_str()) != 0) {
            const auto err = systemError("cannot rename into", target);
            ::unlink(tmp.c_str());
            throw err;
        }
        return;
    }
    // link() fails if the target exists: an atomic "create, never replace".
    if (::link(tmp.c_str(), target.c_str()) != 0) {
        const int saved = errno;
        ::unlink(tmp.c_str());
        if (saved == EEXIST) {
            throw FileExistsError("refusing to overwrite existing file " + target.string());
        }
        errno = saved;
        throw systemError("cannot create", target);
    }
    ::unlink(tmp.c_str());
}

std::string readFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw std::runtime_error("cannot open " + path.string() + ": " + std::strerror(errno));
    }
    std::ostringstream out;
    out << in.rdbuf();
    if (in.bad()) {
        throw std::runtime_error("cannot read " + path.string());
    }
    return out.str();
}

}  // namespace rosa
