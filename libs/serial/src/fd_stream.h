#pragma once
// A ByteStream over a POSIX file descriptor: the termios transport and the pty master.

#include <string>

#include "rosa/serial/byte_stream.h"

namespace rosa::serial::detail {

class FdStream final : public ByteStream {
  public:
    // Takes ownership of `fd`. On a pty master (`isPtyMaster`), "no slave open" (EIO,
    // POLLHUP) means "no data yet", not a lost link, and writes with no reader are dropped.
    FdStream(int fd, std::string description, bool isPtyMaster);
    ~FdStream() override;
    FdStream(const FdStream&) = delete;
    FdStream& operator=(const FdStream&) = delete;

    void write(std::string_view bytes) override;
    std::string read(std::size_t maxBytes, std::chrono::milliseconds timeout) override;
    void discardInput() override;
    std::string description() const override { return description_; }
    int fd() const { return fd_; }

  private:
    int fd_;
    std::string description_;
    bool isPtyMaster_;
};

// Puts `fd` (a tty) in raw mode with `settings`. Throws OpenError naming `path`.
void configureTermios(int fd, const std::string& path, const SerialSettings& settings);

// Opens `path` through termios; `shown` names it in messages. Throws OpenError naming the
// path and the reason.
std::unique_ptr<ByteStream> openTermios(const std::string& path, const std::string& shown,
                                        const SerialSettings& settings);

}  // namespace rosa::serial::detail
