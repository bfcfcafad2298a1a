#include "rosa/core/bounded_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rosa {

namespace {

class Fd {
  public:
    explicit Fd(int fd) : fd_(fd) {}
    ~Fd() {
        if (fd_ >= 0)
            ::close(fd_);
    }
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    int get() const { return fd_; }

  private:
    int fd_;
};

std::string kindOf(mode_t mode) {
    if (S_ISDIR(mode))
        return "a directory";
    if (S_ISFIFO(mode))
        return "a FIFO";
    if (S_ISCHR(mode))
        return "a character device";
    if (S_ISBLK(mode))
        return "a block device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a regular file";
}

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& why) {
    throw BoundedFileError(path.string() + ": " + why);
}

}  // namespace

std::string readBoundedFile(const std::filesystem::path& path, std::size_t maxBytes) {
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
    Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
    if (fd.get() < 0)
        refuse(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0)
        refuse(path, std::string("cannot stat: ") + std::strerror(errno));
    if (!S_ISREG(st.st_mode))
        refuse(path, "is " + kindOf(st.st_mode) + ", not a regular file; refused without reading");
    if (static_cast<unsigned long long>(st.st_size) > maxBytes) {
        refuse(path, "is " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                         std::to_string(maxBytes) + " bytes");
    }
    std::string out;
    out.resize(std::min<std::size_t>(static_cast<std::size_t>(st.st_size), maxBytes) + 1);
    std::size_t used = 0;
    for (;;) {
        if (used == out.size()) {
            if (out.size() > maxBytes) {
                // It grew while we read it: still bounded.
                refuse(path, "grew past the limit of " + std::to_string(maxBytes) +
                                 " bytes while being read");
            }
            out.resize(std::min(out.size() * 2, maxBytes + 1));
        }
        const ssize_t n = ::read(fd.get(), out.data() + used, out.size() - used);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            refuse(path, std::string("cannot read: ") + std::strerror(errno));
        }
        if (n == 0)
            break;
        used += static_cast<std::size_t>(n);
    }
    if (used > maxBytes)
        refuse(path,
               "grew past the limit of " + std::to_string(maxBytes) + " bytes while being read");
    out.resize(used);
    return out;
}

std::size_t bracketNesting(const std::string& text, bool jsonStrings) {
    std::size_t depth = 0, deepest = 0;
    bool inString = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;  // an escaped character never ends the string
            else if (c == '"')
                inString = false;
            continue;
        }
        if (c == '"' && jsonStrings) {
            inString = true;
        } else if (c == '[' || c == '{') {
            deepest = std::max(deepest, ++depth);
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return deepest;
}

}  // namespace rosa
