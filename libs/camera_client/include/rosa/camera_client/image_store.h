#pragma once
// Where ROSA Vision and `rosa vision` keep the frames they store: <folder>/<base><n>.jpg,
// n counting from 0 as in the thesis but never overwriting: a new store continues after
// the highest number already in the folder. Each file is written whole or not at all
// (rosa::writeFileAtomically); a file that appears under the next name meanwhile (another
// program storing there too) moves the count on instead of being replaced. No Qt.
//
// A writer killed mid-write (kill -9) leaves its temporary behind. Temporaries are named
// .rosa-vision-<writer's pid>-<base><n>.jpg.XXXXXX; the first use of a store in a folder
// removes those of ours that are orphans: a regular file of this user with exactly that
// name whose writer pid is gone, or that is older than this process's start (and older
// than a minute, when its pid is another live process's). Nothing else is touched.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace rosa::camera_client {

// The frame was not stored: the folder is missing or unwritable, the disk is full, ...
class StoreError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class ImageStore {
  public:
    // std::invalid_argument for an empty base or one with characters other than
    // [A-Za-z0-9_.-] (a base never names another folder).
    ImageStore(std::filesystem::path folder, std::string base);

    // Stores one JPEG and returns its path. StoreError naming the path and the reason;
    // the number is not used up by a failure.
    std::filesystem::path store(const std::vector<std::uint8_t>& jpeg);

    // The number the next store() takes (scans the folder on first use, and removes the
    // orphaned temporaries then).
    std::uint64_t nextNumber();
    // Orphaned temporaries removed by the first scan.
    std::size_t leftoversRemoved() const { return leftoversRemoved_; }
    // The prefix of this program's temporaries, ".rosa-vision-<pid>-".
    static std::string tempPrefix();
    // Removes the orphaned temporaries in `folder` (see above); returns how many.
    static std::size_t removeLeftovers(const std::filesystem::path& folder);
    const std::filesystem::path& folder() const { return folder_; }
    const std::string& base() const { return base_; }

    // 1 + the highest n of <base><n>.jpg in `folder`, or 0 when there is none (or no folder).
    static std::uint64_t scanNextNumber(const std::filesystem::path& folder,
                                        const std::string& base);

  private:
    std::filesystem::path folder_;
    std::string base_;
    bool scanned_ = false;
    std::size_t leftoversRemoved_ = 0;
    std::uint64_t next_ = 0;
};

}  // namespace rosa::camera_client
