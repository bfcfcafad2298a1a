#pragma once
// Files are written whole or not at all: the bytes go to a temporary file beside the
// target, are flushed to disk, then take the target's name in one step. A reader never
// sees half a file, and an existing file is only replaced when the caller says so.

#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace rosa {

enum class Overwrite { Refuse, Replace };

class FileExistsError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Throws FileExistsError (Overwrite::Refuse and the target exists) or std::runtime_error
// naming the path and the system's reason.
void writeFileAtomically(const std::filesystem::path& target, std::string_view bytes,
                         Overwrite policy = Overwrite::Refuse);
// The same, the temporary named <tempPrefix><target's name>.XXXXXX instead of
// .<target's name>.XXXXXX, so that its writer can recognise (and clean up) its own.
void writeFileAtomically(const std::filesystem::path& target, std::string_view bytes,
                         Overwrite policy, std::string_view tempPrefix);

// Reads a whole file; std::runtime_error naming the path if it cannot.
std::string readFile(const std::filesystem::path& path);

}  // namespace rosa
