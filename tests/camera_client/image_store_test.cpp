// Stored frames: numbered from 0, continued across runs, never overwritten, and a folder
// that cannot take them says why.
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "rosa/camera_client/image_store.h"
#include "rosa/core/atomic_file.h"
#include "rosa/testing/paths.h"

namespace rosa::camera_client {
namespace {

namespace fs = std::filesystem;
const std::vector<std::uint8_t> kJpeg = {0xFF, 0xD8, 0xFF, 0xD9};

TEST(ImageStore, CountsFromZeroAndASecondRunContinues) {
    testing::TempDir dir;
    {
        ImageStore store(dir.path(), "rover");
        EXPECT_EQ(store.store(kJpeg), dir.path() / "rover0.jpg");
        EXPECT_EQ(store.store(kJpeg), dir.path() / "rover1.jpg");
    }
    ImageStore again(dir.path(), "rover");
    EXPECT_EQ(again.nextNumber(), 2u);
    EXPECT_EQ(again.store(kJpeg), dir.path() / "rover2.jpg");
    // Another base in the same folder counts on its own.
    ImageStore other(dir.path(), "rov");
    EXPECT_EQ(other.store(kJpeg), dir.path() / "rov0.jpg");
    EXPECT_EQ(readFile(dir.path() / "rover2.jpg"), std::string(kJpeg.begin(), kJpeg.end()));
}

TEST(ImageStore, NeverOverwritesAndSkipsForeignNames) {
    testing::TempDir dir;
    writeFileAtomically(dir.path() / "image7.jpg", "seven");
    writeFileAtomically(dir.path() / "image12.png", "not a jpg");
    writeFileAtomically(dir.path() / "imagex3.jpg", "not a number");
    ImageStore store(dir.path(), "image");
    EXPECT_EQ(store.nextNumber(), 8u);
    // A file appearing under the next name meanwhile is kept; the store moves on.
    writeFileAtomically(dir.path() / "image8.jpg", "eight");
    EXPECT_EQ(store.store(kJpeg), dir.path() / "image9.jpg");
    EXPECT_EQ(readFile(dir.path() / "image8.jpg"), "eight");
    EXPECT_EQ(readFile(dir.path() / "image7.jpg"), "seven");
}

// A pid that was a process and is gone now (a writer killed with -9 is just that).
pid_t deadPid() {
    const pid_t child = ::fork();
    if (child == 0)
        ::_exit(0);
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
}

void makeOld(const fs::path& path) {
    const struct timeval old[2] = {{::time(nullptr) - 3600, 0}, {::time(nullptr) - 3600, 0}};
    ASSERT_EQ(::lutimes(path.c_str(), old), 0) << path;
}

TEST(ImageStore, TheTemporariesOfAKilledWriterAreRemovedAtTheNextStartAndNothingElse) {
    testing::TempDir dir;
    const fs::path d = dir.path();
    const std::string dead = std::to_string(deadPid());
    const std::string self = std::to_string(::getpid());
    // Ours, orphaned: the writer is gone (kill -9 mid-write), however new the file.
    writeFileAtomically(d / (".rosa-vision-" + dead + "-rover3.jpg.Ab12Cd"), "half");
    writeFileAtomically(d / (".rosa-vision-" + dead + "-crater.v2_17.jpg.zzzzzz"), "half");
    // Ours, with this process's pid but older than its start: a process before us.
    writeFileAtomically(d / (".rosa-vision-" + self + "-rover4.jpg.Q1w2E3"), "half");
    makeOld(d / (".rosa-vision-" + self + "-rover4.jpg.Q1w2E3"));
    // Kept: a live writer's (pid 1 is alive), new; a user's hidden files; a name that is
    // nearly ours; a link named like ours (never followed, never removed); a folder.
    const std::vector<std::string> kept = {
        ".rosa-vision-1-rover5.jpg.Xy12Zw",
        ".rover3.jpg.Ab12Cd",
        ".rosa-vision-" + dead + "-rover.jpg.Ab12Cd",  // no number
        ".rosa-vision-" + dead + "-rover3.jpg.Ab12",   // not mkstemp's six
        ".rosa-vision-" + dead + "-rover3.png.Ab12Cd",
        "rosa-vision-" + dead + "-rover3.jpg.Ab12Cd",
        ".rosa-vision-x" + dead + "-rover3.jpg.Ab12Cd",
        "rover2.jpg"};
    for (const std::string& name : kept)
        writeFileAtomically(d / name, "keep");
    const fs::path target = dir.path() / "precious.txt";
    writeFileAtomically(target, "a user's file");
    fs::create_symlink(target, d / (".rosa-vision-" + dead + "-rover6.jpg.Link01"));
    fs::create_directory(d / (".rosa-vision-" + dead + "-rover7.jpg.Dir001"));

    ImageStore store(d, "rover");
    EXPECT_EQ(store.nextNumber(), 3u);  // rover2.jpg is the highest
    EXPECT_EQ(store.leftoversRemoved(), 3u);
    EXPECT_FALSE(fs::exists(d / (".rosa-vision-" + dead + "-rover3.jpg.Ab12Cd")));
    EXPECT_FALSE(fs::exists(d / (".rosa-vision-" + dead + "-crater.v2_17.jpg.zzzzzz")));
    EXPECT_FALSE(fs::exists(d / (".rosa-vision-" + self + "-rover4.jpg.Q1w2E3")));
    for (const std::string& name : kept)
        EXPECT_TRUE(fs::exists(d / name)) << name;
    EXPECT_TRUE(fs::is_symlink(d / (".rosa-vision-" + dead + "-rover6.jpg.Link01")));
    EXPECT_EQ(readFile(target), "a user's file");
    EXPECT_TRUE(fs::is_directory(d / (".rosa-vision-" + dead + "-rover7.jpg.Dir001")));
    // This process's own temporaries carry its pid, so a later start can tell them apart.
    EXPECT_EQ(ImageStore::tempPrefix(), ".rosa-vision-" + self + "-");
    EXPECT_EQ(store.store(kJpeg), d / "rover3.jpg");
    EXPECT_EQ(ImageStore::removeLeftovers(d), 0u);  // nothing of ours is left over
}

TEST(ImageStore, RefusesABaseThatNamesAnotherFolder) {
    EXPECT_THROW(ImageStore("/tmp", ""), std::invalid_argument);
    EXPECT_THROW(ImageStore("/tmp", "../x"), std::invalid_argument);
    EXPECT_THROW(ImageStore("/tmp", "a/b"), std::invalid_argument);
}

TEST(ImageStore, AMissingFolderIsAStoreErrorAndNothingIsUsedUp) {
    testing::TempDir dir;
    ImageStore store(dir.path() / "absent", "image");
    try {
        store.store(kJpeg);
        ADD_FAILURE() << "stored into a missing folder";
    } catch (const StoreError& e) {
        EXPECT_NE(std::string(e.what()).find("absent"), std::string::npos) << e.what();
    }
    fs::create_directory(dir.path() / "absent");
    EXPECT_EQ(store.store(kJpeg), dir.path() / "absent" / "image0.jpg");
}

// A folder this process cannot write: mode 0555, or (as root, whom modes do not stop) a
// read-only tmpfs mounted on it.
class ReadOnlyFolder {
  public:
    explicit ReadOnlyFolder(const fs::path& path, const char* options = "ro,size=64k")
        : path_(path) {
        fs::create_directory(path_);
        if (::geteuid() != 0) {
            fs::permissions(path_, fs::perms::owner_read | fs::perms::owner_exec);
            ok_ = true;
        } else {
            mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, options) == 0;
            ok_ = mounted_;
        }
    }
    ~ReadOnlyFolder() {
        if (mounted_)
            ::umount(path_.c_str());
        fs::permissions(path_, fs::perms::owner_all);
    }
    bool ok() const { return ok_; }

  private:
    fs::path path_;
    bool mounted_ = false;
    bool ok_ = false;
};

TEST(ImageStore, AReadOnlyFolderIsAStoreErrorNamingThePath) {
    testing::TempDir dir;
    ReadOnlyFolder folder(dir.path() / "ro");
    if (!folder.ok())
        GTEST_SKIP() << "cannot make a read-only folder here (root without mount rights)";
    ImageStore store(dir.path() / "ro", "image");
    try {
        store.store(kJpeg);
        ADD_FAILURE() << "stored into a read-only folder";
    } catch (const StoreError& e) {
        EXPECT_NE(std::string(e.what()).find("ro"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_empty(dir.path() / "ro"));  // no half file left behind
}

TEST(ImageStore, AFullDiskLeavesNoHalfFile) {
    if (::geteuid() != 0)
        GTEST_SKIP() << "needs root to mount a small tmpfs";
    testing::TempDir dir;
    const fs::path small = dir.path() / "small";
    fs::create_directory(small);
    if (::mount("tmpfs", small.c_str(), "tmpfs", 0, "size=64k") != 0)
        GTEST_SKIP() << "cannot mount a tmpfs here";
    struct Unmount {
        fs::path p;
        ~Unmount() { ::umount(p.c_str()); }
    } unmount{small};
    ImageStore store(small, "image");
    const std::vector<std::uint8_t> big(40 * 1024, 0xFF);
    EXPECT_EQ(store.store(big), small / "image0.jpg");
    EXPECT_THROW(store.store(big), StoreError);  // the second does not fit
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(small))
        names.push_back(entry.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"image0.jpg"});
}

}  // namespace
}  // namespace rosa::camera_client
