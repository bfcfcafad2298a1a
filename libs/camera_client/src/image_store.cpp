#include "rosa/camera_client/image_store.h"

#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <ctime>
#include <string_view>

#include "rosa/core/atomic_file.h"

namespace rosa::camera_client {

namespace {

constexpr std::string_view kTempTag = ".rosa-vision-";

// When this program started (close enough: when its libraries were loaded).
const std::time_t kProcessStart = std::time(nullptr);

bool allOf(std::string_view s, int (*is)(int)) {
    return !s.empty() && std::all_of(s.begin(), s.end(),
                                     [is](char c) { return is(static_cast<unsigned char>(c)); });
}

// ".rosa-vision-<pid>-<base><n>.jpg.XXXXXX" -> the pid; 0 when the name is not one of ours.
pid_t leftoverPid(std::string_view name) {
    if (name.substr(0, kTempTag.size()) != kTempTag)
        return 0;
    name.remove_prefix(kTempTag.size());
    const std::size_t dash = name.find('-');
    if (dash == std::string_view::npos || dash > 9)
        return 0;
    const std::string_view pid = name.substr(0, dash);
    if (!allOf(pid, &::isdigit))
        return 0;
    name.remove_prefix(dash + 1);
    // <base><n>.jpg.XXXXXX: mkstemp's six letters or digits, after ".jpg.".
    if (name.size() < 1 + 1 + 11)
        return 0;
    const std::string_view random = name.substr(name.size() - 6);
    if (!allOf(random, &::isalnum) || name.substr(name.size() - 11, 5) != ".jpg.")
        return 0;
    std::string_view stem = name.substr(0, name.size() - 11);  // <base><n>
    std::size_t digits = 0;
    while (digits < stem.size() &&
           std::isdigit(static_cast<unsigned char>(stem[stem.size() - 1 - digits])))
        ++digits;
    if (digits == 0 || digits == stem.size())
        return 0;
    for (char c : stem.substr(0, stem.size() - digits))
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
            return 0;
    const long value = std::stol(std::string(pid));
    return value > 0 ? static_cast<pid_t>(value) : 0;
}

bool processGone(pid_t pid) {
    return ::kill(pid, 0) != 0 && errno == ESRCH;
}

}  // namespace

std::string ImageStore::tempPrefix() {
    return std::string(kTempTag) + std::to_string(::getpid()) + "-";
}

std::size_t ImageStore::removeLeftovers(const std::filesystem::path& folder) {
    std::size_t removed = 0;
    std::error_code error;
    const std::time_t now = std::time(nullptr);
    for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end;
         it.increment(error)) {
        const std::string name = it->path().filename().string();
        const pid_t pid = leftoverPid(name);
        if (pid == 0)
            continue;
        struct stat st {};
        // Never through a link, never someone else's, never anything but a plain file.
        if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode) ||
            st.st_uid != ::geteuid())
            continue;
        const bool beforeUs = st.st_mtime < kProcessStart;
        bool orphan = false;
        if (processGone(pid))
            orphan = true;
        else if (pid == ::getpid())
            orphan = beforeUs;  // a process before us had our pid: no write of ours is open
        else
            orphan = beforeUs && now - st.st_mtime > 60;  // a live writer never takes a minute
        if (orphan && ::unlink(it->path().c_str()) == 0)
            ++removed;
    }
    return removed;
}

ImageStore::ImageStore(std::filesystem::path folder, std::string base)
    : folder_(std::move(folder)), base_(std::move(base)) {
    if (base_.empty())
        throw std::invalid_argument("the image name base is empty");
    for (char c : base_) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
            throw std::invalid_argument("the image name base \"" + base_ +
                                        "\" may hold only letters, digits, '_', '-' and '.'");
    }
    if (folder_.empty())
        throw std::invalid_argument("no folder to store the images in");
}

std::uint64_t ImageStore::scanNextNumber(const std::filesystem::path& folder,
                                         const std::string& base) {
    std::uint64_t next = 0;
    std::error_code error;
    for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end;
         it.increment(error)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= base.size() + 4 || name.compare(0, base.size(), base) != 0 ||
            name.compare(name.size() - 4, 4, ".jpg") != 0)
            continue;
        const std::string_view digits(name.data() + base.size(), name.size() - base.size() - 4);
        if (digits.size() > 18 || digits.empty())
            continue;
        bool allDigits = true;
        for (char c : digits)
            allDigits = allDigits && std::isdigit(static_cast<unsigned char>(c));
        if (!allDigits)
            continue;
        next = std::max<std::uint64_t>(next, std::stoull(std::string(digits)) + 1);
    }
    return next;
}

std::uint64_t ImageStore::nextNumber() {
    if (!scanned_) {
        leftoversRemoved_ = removeLeftovers(folder_);
        next_ = scanNextNumber(folder_, base_);
        scanned_ = true;
    }
    return next_;
}

std::filesystem::path ImageStore::store(const std::vector<std::uint8_t>& jpeg) {
    const std::string_view bytes(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
    for (int attempt = 0; attempt < 1000; ++attempt) {
        const std::filesystem::path target =
            folder_ / (base_ + std::to_string(nextNumber()) + ".jpg");
        try {
            writeFileAtomically(target, bytes, Overwrite::Refuse, tempPrefix());
            ++next_;
            return target;
        } catch (const FileExistsError&) {
            // Someone stored under this name since the scan: count on from what is there.
            next_ = std::max(next_ + 1, scanNextNumber(folder_, base_));
        } catch (const std::exception& e) {
            throw StoreError(e.what());
        }
    }
    throw StoreError("cannot find a free name for " + base_ + "<n>.jpg in " + folder_.string());
}

}  // namespace rosa::camera_client
