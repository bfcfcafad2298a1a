// Issue 11: a FIFO or /dev/zero given where a file belongs hung the reader with memory
// growing without bound. readBoundedFile refuses both without blocking.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>

#include "rosa/core/bounded_file.h"
#include "rosa/testing/paths.h"

using ::testing::HasSubstr;

namespace {

std::string errorOf(const std::filesystem::path& path, std::size_t limit) {
    try {
        rosa::readBoundedFile(path, limit);
    } catch (const rosa::BoundedFileError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST(BoundedFile, ReadsARegularFileWithinTheLimit) {
    rosa::testing::TempDir dir;
    const auto file = dir.path() / "a.txt";
    std::ofstream(file) << "twelve bytes";
    EXPECT_EQ(rosa::readBoundedFile(file, 12), "twelve bytes");
    EXPECT_EQ(rosa::readBoundedFile(file, 1000), "twelve bytes");
    const std::string over = errorOf(file, 11);
    EXPECT_THAT(over, HasSubstr(file.string()));
    EXPECT_THAT(over, HasSubstr("12 bytes, more than the limit of 11"));
}

TEST(BoundedFile, RefusesAFifoWithoutBlocking) {
    rosa::testing::TempDir dir;
    const auto fifo = dir.path() / "pipe";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const auto start = std::chrono::steady_clock::now();
    const std::string e = errorOf(fifo, 1000);  // no writer: a blocking open would never return
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
    EXPECT_THAT(e, HasSubstr(fifo.string()));
    EXPECT_THAT(e, HasSubstr("a FIFO, not a regular file"));
}

TEST(BoundedFile, RefusesDevicesDirectoriesAndMissingFiles) {
    EXPECT_THAT(errorOf("/dev/zero", 1000), HasSubstr("/dev/zero: is a character device"));
    rosa::testing::TempDir dir;
    EXPECT_THAT(errorOf(dir.path(), 1000), HasSubstr("a directory"));
    EXPECT_THAT(errorOf(dir.path() / "none", 1000), HasSubstr("cannot open"));
    // A symlink to a device is the device.
    const auto link = dir.path() / "capture.json";
    std::filesystem::create_symlink("/dev/zero", link);
    EXPECT_THAT(errorOf(link, 1000), HasSubstr("character device"));
}

TEST(BoundedFile, BracketNesting) {
    EXPECT_EQ(rosa::bracketNesting("{}", true), 1u);
    EXPECT_EQ(rosa::bracketNesting(R"({"a": [1, {"b": [[]]}]})", true), 5u);
    EXPECT_EQ(rosa::bracketNesting(R"({"a": "[[[[\"[[["})", true), 1u);  // inside a string
    EXPECT_EQ(rosa::bracketNesting(R"({"a": "[[[["})", false), 5u);      // every bracket
    EXPECT_EQ(rosa::bracketNesting(std::string(50000, '['), true), 50000u);
}
