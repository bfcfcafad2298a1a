#pragma once
// Real photographs we did not make: OpenCV's own stereo calibration sample, 13 pairs of a
// 9x6-inner-corner chessboard taken by two side-by-side 640x480 cameras (left01.jpg ...
// right14.jpg, no 10; the list is the sample's stereo_calib.xml). Debian ships them in the
// opencv-doc package (scripts/setup.sh installs it); ROSA_OPENCV_SAMPLE_DIR points
// elsewhere. Their square size is not in the data: lengths come out in the unit of the
// square given (the tests give 25 mm), and only ratios are compared.

#include <opencv2/core.hpp>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rosa::testing {

inline std::filesystem::path openCvSampleDir() {
    const char* env = std::getenv("ROSA_OPENCV_SAMPLE_DIR");
    return env != nullptr && *env != '\0'
               ? std::filesystem::path(env)
               : std::filesystem::path("/usr/share/doc/opencv-doc/examples/data");
}

inline std::string openCvSampleMissing() {
    return "OpenCV's stereo calibration sample (left01.jpg ... right14.jpg and "
           "stereo_calib.xml, Debian package opencv-doc, installed by scripts/setup.sh) is "
           "not in " +
           openCvSampleDir().string() + " (or ROSA_OPENCV_SAMPLE_DIR)";
}

struct OpenCvSample {
    std::vector<std::string> left, right;  // the same moments, in stereo_calib.xml's order
};

// The sample's pairs as stereo_calib.xml lists them (left, right, left, ...); empty when
// the list or any image is missing.
inline std::optional<OpenCvSample> openCvSample() {
    const auto dir = openCvSampleDir();
    const auto list = dir / "stereo_calib.xml";
    if (!std::filesystem::is_regular_file(list)) {
        return std::nullopt;
    }
    cv::FileStorage fs(list.string(), cv::FileStorage::READ);
    const cv::FileNode n = fs.getFirstTopLevelNode();
    if (n.type() != cv::FileNode::SEQ || n.size() != 26) {
        return std::nullopt;
    }
    OpenCvSample sample;
    size_t k = 0;
    for (const auto& item : n) {
        const auto file = dir / static_cast<std::string>(item);
        if (!std::filesystem::is_regular_file(file)) {
            return std::nullopt;
        }
        (k++ % 2 == 0 ? sample.left : sample.right).push_back(file.string());
    }
    return sample;
}

}  // namespace rosa::testing
