#include <gtest/gtest.h>

#include <filesystem>

#include "rosa/core/atomic_file.h"
#include "rosa/testing/paths.h"

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
    rosa::testing::TempDir dir;
    const auto target = dir.path() / "out.txt";
    rosa::writeFileAtomically(target, "hello");
    EXPECT_EQ(rosa::readFile(target), "hello");
    int entries = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path()))
        ++entries;
    EXPECT_EQ(entries, 1);
}

TEST(AtomicFile, RefusesToOverwriteUnlessTold) {
    rosa::testing::TempDir dir;
    const auto target = dir.path() / "out.txt";
    rosa::writeFileAtomically(target, "first");
    EXPECT_THROW(rosa::writeFileAtomically(target, "second"), rosa::FileExistsError);
    EXPECT_EQ(rosa::readFile(target), "first");
    rosa::writeFileAtomically(target, "second", rosa::Overwrite::Replace);
    EXPECT_EQ(rosa::readFile(target), "second");
}

TEST(AtomicFile, MissingFolderIsAnErrorNamingThePath) {
    rosa::testing::TempDir dir;
    const auto target = dir.path() / "no-such-dir" / "out.txt";
    try {
        rosa::writeFileAtomically(target, "x");
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("out.txt"), std::string::npos) << e.what();
    }
}
