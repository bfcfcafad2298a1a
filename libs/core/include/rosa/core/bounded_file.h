#pragma once
// Reading input files that may be hostile or simply wrong: only a regular file, only up to
// a size limit. A FIFO, a terminal or /dev/zero given where a file belongs is refused
// before a single byte is read (it would block, or never end), and so is a file larger
// than the caller's limit (docs/threat-model.md, "Files and devices").

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rosa {

class BoundedFileError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The limits the suite's readers use.
inline constexpr std::size_t kMaxManifestBytes = 4u << 20;     // capture.json: 4 MiB
inline constexpr std::size_t kMaxCalibrationBytes = 1u << 20;  // calibration YAML: 1 MiB
inline constexpr std::size_t kMaxImageFileBytes = 64u << 20;   // one frame file: 64 MiB

// The whole of `path`, which must be a regular file of at most `maxBytes` bytes. Opens it
// with O_NONBLOCK and checks it with fstat before reading, so a FIFO or a device never
// blocks the caller. Throws BoundedFileError naming the path and the reason (not a regular
// file, too large, cannot open or read).
std::string readBoundedFile(const std::filesystem::path& path, std::size_t maxBytes);

// The deepest nesting of brackets ([ and {) in `text`, for refusing documents a recursive
// parser would overflow the stack on. With `jsonStrings` brackets inside JSON strings
// ("...", with \ escapes) do not count; without, every bracket counts (fail closed).
std::size_t bracketNesting(const std::string& text, bool jsonStrings);

}  // namespace rosa
