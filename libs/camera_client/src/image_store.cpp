#include "rosa/camera_client/image_store.h"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "rosa/core/atomic_file.h"

namespace rosa::camera_client {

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
            writeFileAtomically(target, bytes, Overwrite::Refuse);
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
