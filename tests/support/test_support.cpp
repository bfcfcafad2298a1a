#include <unistd.h>

#include <cstdlib>
#include <string>
#include <system_error>

#include "rosa/testing/paths.h"

namespace rosa::testing {
namespace {

// The environment wins (a test run against an installed tree); the trees this test was
// built from otherwise.
std::filesystem::path fromEnv(const char* name, const char* builtIn) {
    const char* value = std::getenv(name);
    return (value != nullptr && *value != '\0') ? value : builtIn;
}

}  // namespace

std::filesystem::path sourceDir() {
    return fromEnv("ROSA_SOURCE_DIR", ROSA_TEST_SOURCE_DIR);
}
std::filesystem::path binaryDir() {
    return fromEnv("ROSA_BINARY_DIR", ROSA_TEST_BINARY_DIR);
}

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
