// libFuzzer target: arbitrary bytes as a capture set's manifest (capture.json). Anything
// that is not a valid manifest must end in CaptureError (or a JSON parse error), never a
// crash; a manifest that loads must write back to JSON that loads to the same JSON, and
// nest no deeper than kMaxManifestNesting (its writer and comparison recurse). The seed
// corpus (fuzz/corpus/capture_manifest) holds a manifest whose "truth" nests too deep.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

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
    // Depth of what loaded, without recursion: a deeper one must have been refused.
    std::vector<std::pair<const nlohmann::json*, std::size_t>> todo{{&doc, 1}};
    while (!todo.empty()) {
        const auto [node, depth] = todo.back();
        todo.pop_back();
        if (!node->is_structured())
            continue;
        if (depth > kMaxManifestNesting)
            __builtin_trap();
        for (const auto& child : *node)
            todo.emplace_back(&child, depth + 1);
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
