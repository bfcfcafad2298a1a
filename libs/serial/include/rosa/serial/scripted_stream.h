#pragma once
// A ByteStream for unit tests: the test feeds bytes the "device" sends, reads back what the
// code under test wrote, and can make the link fail. Replies can be scripted per write.

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>

#include "rosa/serial/byte_stream.h"

namespace rosa::serial {

class ScriptedStream final : public ByteStream {
  public:
    // Called with each write; returns bytes to queue for reading (may be empty).
    using Responder = std::function<std::string(std::string_view written)>;

    void write(std::string_view bytes) override;
    std::string read(std::size_t maxBytes, std::chrono::milliseconds timeout) override;
    void discardInput() override;
    std::string description() const override { return "scripted stream"; }

    void feed(std::string_view bytes);       // bytes the device sends
    void setResponder(Responder responder);  // reply to each write
    std::string written() const;             // everything written so far
    std::string takeWritten();               // ... and forget it
    void failLink(bool failed = true);       // later reads and writes throw LinkLostError

  private:
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::string input_;
    std::string output_;
    Responder responder_;
    bool failed_ = false;
};

}  // namespace rosa::serial
