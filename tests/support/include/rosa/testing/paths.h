#pragma once

#include <filesystem>
#include <string>

namespace rosa::testing {

// The source and build trees the tests were built from (ROSA_SOURCE_DIR and
// ROSA_BINARY_DIR in the environment override them).
std::filesystem::path sourceDir();
std::filesystem::path binaryDir();

// A fresh empty folder under the system's temporary folder, removed when this goes away.
class TempDir {
  public:
    explicit TempDir(const std::string& prefix = "rosa-test");
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
};

}  // namespace rosa::testing
