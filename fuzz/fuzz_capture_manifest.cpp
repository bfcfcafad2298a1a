// libFuzzer target: arbitrary bytes as a capture set's manifest (capture.json). Anything
// that is not a valid manifest must end in CaptureError (or a JSON parse error), never a
// crash; a manifest that loads must write back to JSON that loads to the same JSON.
#include <cstddef>
#include <cstdint>

#include "rosa/capture/capture_set.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace rosa::capture;
    const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
    if (doc.is_discarded()) {
        return 0;
    }
    Manifest manifest;
    try {
        manifest = manifestFromJson(doc, "fuzz");
    } catch (const CaptureError&) {
        return 0;
    }
    const nlohmann::json written = toJson(manifest);
    try {
        if (toJson(manifestFromJson(written, "fuzz")) != written) {
            __builtin_trap();
        }
    } catch (const CaptureError&) {
        __builtin_trap();  // what the writer writes, the reader must read
    }
    return 0;
}
