#pragma once
// The wire side of fault injection: a simulator writes its replies through a FaultStream,
// which applies a FaultPlan (junk before the first byte, a slow reply, a reply split in
// two writes, a dropped byte) on the way to the real stream.

#include <cstdint>
#include <mutex>
#include <string_view>

#include "rosa/core/clock.h"
#include "rosa/serial/byte_stream.h"
#include "rosa/serial/faults.h"

namespace rosa::serial {

class FaultStream final : public ByteStream {
  public:
    // `out` and `clock` must outlive this. Delays run on `clock`, so a simulator with a
    // time scale also makes its slow replies faster.
    FaultStream(ByteStream& out, FaultPlan plan, Clock& clock);

    // A reply: junk first (once), then the slow delay, then the bytes, split if asked.
    void write(std::string_view bytes) override;
    // Bytes that leave the device as they happen (echo, asynchronous `!P`): junk first
    // (once) and dropped bytes, but no delay or split.
    void writeImmediate(std::string_view bytes);

    std::string read(std::size_t maxBytes, std::chrono::milliseconds timeout) override;
    void discardInput() override;
    std::string description() const override;

    const FaultPlan& plan() const { return plan_; }
    // Sends the junk again before the next byte (a device that was power-cycled).
    void rearmJunk();

  private:
    void send(std::string_view bytes);  // junk (once) and byte dropping; caller holds mutex_

    ByteStream& out_;
    FaultPlan plan_;
    Clock& clock_;
    std::mutex mutex_;
    bool junkSent_ = false;
    std::uint64_t bytesSent_ = 0;
};

}  // namespace rosa::serial
