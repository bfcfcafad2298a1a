// libFuzzer target: the hub's and the client's handshake state machines fed with
// arbitrary frames. Neither may crash, and neither may ever accept without the secret:
// the fuzzer does not know it, so an Accepted verdict is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "rosa/hub/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace rosa::hub::wire;
    const std::string secret = "fuzz-deployment-secret-not-in-the-input";
    Nonce hubNonce{};
    Nonce clientNonce{};
    for (std::size_t i = 0; i < kNonceBytes; ++i) {
        hubNonce[i] = static_cast<std::uint8_t>(i * 7 + 1);
        clientNonce[i] = static_cast<std::uint8_t>(i * 13 + 5);
    }
    HubHandshake hub(secret, hubNonce);
    ClientHandshake client(secret, clientNonce);
    FrameDecoder decoder(kHandshakeMaxBody);
    bool hubDone = false;
    bool clientDone = false;
    try {
        decoder.feed(data, size);
        while (auto frame = decoder.next()) {
            if (!hubDone) {
                try {
                    hub.onFrame(*frame);
                } catch (const ProtocolError&) {
                    hubDone = true;
                }
                if (hub.verdict() == HubHandshake::Verdict::Accepted)
                    __builtin_trap();
                if (hub.verdict() != HubHandshake::Verdict::InProgress)
                    hubDone = true;
            }
            if (!clientDone) {
                try {
                    client.onFrame(*frame);
                } catch (const ProtocolError&) {
                    clientDone = true;
                }
                if (client.verdict() == ClientHandshake::Verdict::Accepted)
                    __builtin_trap();
                if (client.verdict() != ClientHandshake::Verdict::InProgress)
                    clientDone = true;
            }
        }
    } catch (const ProtocolError&) {
    }
    return 0;
}
