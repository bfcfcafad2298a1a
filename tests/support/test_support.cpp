#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <system_error>

#include "rosa/testing/paths.h"

namespace rosa::testing {
namespace {

std::filesystem::path fromEnv(const char* name) {
    const char* value = std::getenv(name);
    if (value == nullptr || *value == '\0') {
        throw std::runtime_error(std::string(name) + " is not set: run the tests through ctest");
    }
    return value;
}

}  // namespace

std::filesystem::path sourceDir() { return fromEnv("ROSA_SOURCE_DIR"); }
std::filesystem::path binaryDir() { return fromEnv("ROSA_BINARY_DIR"); }

TempDir::TempDir(const std::string& prefix) {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
        throw std::system_error(errno, std::generic_category(), "mkdtemp " + tmpl);
    }
    path_ = tmpl;
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

}  // namespace rosa::testing
