// libFuzzer target: arbitrary bytes into the frame decoder, every complete frame's body
// through its decoder. Malformed input must end in ProtocolError, never a crash, a leak,
// or an allocation beyond the size limit.
#include <cstddef>
#include <cstdint>

#include "rosa/hub/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace rosa::hub::wire;
    if (size == 0)
        return 0;
    // The first byte picks how the stream is cut into reads, to exercise partial frames.
    const std::size_t chunk = 1 + data[0] % 16;
    ++data;
    --size;
    FrameDecoder decoder(64 * 1024);
    try {
        for (std::size_t at = 0; at < size; at += chunk) {
            const std::size_t n = at + chunk <= size ? chunk : size - at;
            decoder.feed(data + at, n);
            // What the hub's budget counts is what the decoder holds; a frame is unfinished
            // exactly while something is buffered and next() has nothing whole.
            if (decoder.heldBytes() < decoder.buffered())
                __builtin_trap();
            while (auto frame = decoder.next()) {
                try {
                    validateBody(*frame);
                    // Whatever decodes must encode back to the same bytes.
                    if (frame->type == FrameType::Message) {
                        const auto body = decodeMessage(frame->body);
                        if (encode(body) != frame->body)
                            __builtin_trap();
                    } else if (frame->type == FrameType::ModuleList) {
                        if (encode(decodeModuleList(frame->body)) != frame->body)
                            __builtin_trap();
                    } else if (frame->type == FrameType::Subscribe) {
                        const auto body = decodeSubscribe(frame->body);
                        // A has-minor flag of 0 with a non-zero minor is not canonical.
                        if (body.subscription.minor && encode(body) != frame->body) {
                            __builtin_trap();
                        }
                    }
                } catch (const ProtocolError&) {
                }
            }
            if (decoder.midFrame() != (decoder.buffered() > 0))
                __builtin_trap();
        }
        decoder.clear();
        if (decoder.heldBytes() != 0 || decoder.midFrame())
            __builtin_trap();
    } catch (const ProtocolError&) {
    }
    return 0;
}
