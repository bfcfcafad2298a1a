#include "rosa/capture/capture_set.h"

#include "rosa/core/atomic_file.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdint>
#include <set>

namespace rosa::capture {

const char* toString(Camera camera) {
    return camera == Camera::Left ? "left" : "right";
}

Camera cameraFromString(const std::string& name) {
    if (name == "left") {
        return Camera::Left;
    }
    if (name == "right") {
        return Camera::Right;
    }
    throw std::invalid_argument("unknown camera '" + name + "' (left or right)");
}

namespace {

bool sameLeds(std::vector<Led> a, std::vector<Led> b) {
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    return a == b;
}

std::string describe(const cv::Rect& r) {
    return "[" + std::to_string(r.x) + ", " + std::to_string(r.y) + ", " + std::to_string(r.width) +
           ", " + std::to_string(r.height) + "]";
}

[[noreturn]] void fail(const std::string& origin, const std::string& why) {
    throw CaptureError(origin + ": " + why);
}

}  // namespace

std::vector<const Frame*> Manifest::find(Camera camera, const std::vector<Led>& lit) const {
    std::vector<const Frame*> out;
    for (const auto& f : frames) {
        if (f.camera == camera && sameLeds(f.lit, lit)) {
            out.push_back(&f);
        }
    }
    return out;
}

cv::Rect Manifest::region(const Frame& frame) const {
    return frame.roi ? *frame.roi : cv::Rect(cv::Point(0, 0), imageSize);
}

std::vector<Led> Manifest::ledsCaptured() const {
    std::vector<Led> out;
    for (Led led : kAllLeds) {
        if (!find(Camera::Left, {led}).empty() && !find(Camera::Right, {led}).empty()) {
            out.push_back(led);
        }
    }
    return out;
}

nlohmann::json toJson(const Manifest& m) {
    nlohmann::json frames = nlohmann::json::array();
    for (const auto& f : m.frames) {
        nlohmann::json lit = nlohmann::json::array();
        for (Led led : f.lit) {
            lit.push_back(ledName(led));
        }
        nlohmann::json frame = {{"camera", toString(f.camera)}, {"lit", lit}, {"file", f.file}};
        if (f.roi) {
            frame["roi"] = {f.roi->x, f.roi->y, f.roi->width, f.roi->height};
        }
        frames.push_back(frame);
    }
    nlohmann::json doc = {{"format", kFormat},
                          {"image_size", {m.imageSize.width, m.imageSize.height}},
                          {"ptu", {{"pan_deg", m.panDeg}, {"tilt_deg", m.tiltDeg}}},
                          {"frames", frames}};
    if (m.truth) {
        doc["truth"] = *m.truth;
    }
    return doc;
}

Manifest manifestFromJson(const nlohmann::json& doc, const std::string& origin) {
    Manifest m;
    if (!doc.is_object()) {
        fail(origin, "the manifest must be a JSON object");
    }
    if (!doc.contains("format") || doc["format"] != kFormat) {
        fail(origin, std::string("\"format\" must be \"") + kFormat + "\"");
    }
    const auto& size = doc.value("image_size", nlohmann::json());
    if (!size.is_array() || size.size() != 2 || !size[0].is_number_integer() ||
        !size[1].is_number_integer() || size[0].get<int>() < 1 || size[1].get<int>() < 1) {
        fail(origin, "\"image_size\" must be [width, height] in whole pixels");
    }
    m.imageSize = cv::Size(size[0].get<int>(), size[1].get<int>());
    const auto& ptu = doc.value("ptu", nlohmann::json());
    if (!ptu.is_object() || !ptu.contains("pan_deg") || !ptu.contains("tilt_deg") ||
        !ptu["pan_deg"].is_number() || !ptu["tilt_deg"].is_number()) {
        fail(origin, "\"ptu\" must hold the numbers \"pan_deg\" and \"tilt_deg\"");
    }
    m.panDeg = ptu["pan_deg"].get<double>();
    m.tiltDeg = ptu["tilt_deg"].get<double>();
    const auto& frames = doc.value("frames", nlohmann::json());
    if (!frames.is_array()) {
        fail(origin, "\"frames\" must be a list");
    }
    std::set<std::string> files;
    for (size_t i = 0; i < frames.size(); ++i) {
        const auto& f = frames[i];
        const std::string where = "frames[" + std::to_string(i) + "]";
        if (!f.is_object() || !f.contains("camera") || !f["camera"].is_string() ||
            !f.contains("lit") || !f["lit"].is_array() || !f.contains("file") ||
            !f["file"].is_string()) {
            fail(origin, where + " must hold \"camera\", \"lit\" (a list) and \"file\"");
        }
        Frame frame;
        try {
            frame.camera = cameraFromString(f["camera"].get<std::string>());
            for (const auto& led : f["lit"]) {
                if (!led.is_string()) {
                    throw std::invalid_argument("LED names must be strings");
                }
                frame.lit.push_back(parseLedName(led.get<std::string>()));
            }
        } catch (const std::invalid_argument& e) {
            fail(origin, where + ": " + e.what());
        }
        frame.file = f["file"].get<std::string>();
        const std::filesystem::path file(frame.file);
        if (frame.file.empty() || file.is_absolute() || file.has_parent_path() ||
            frame.file == "." || frame.file == "..") {
            fail(origin, where + ": \"file\" must be a plain file name in the set's folder");
        }
        if (!files.insert(frame.file).second) {
            fail(origin, where + ": file \"" + frame.file + "\" listed twice");
        }
        if (f.contains("roi")) {
            const auto& roi = f["roi"];
            const auto whole = [&roi](size_t k) { return roi[k].is_number_integer(); };
            if (!roi.is_array() || roi.size() != 4 || !whole(0) || !whole(1) || !whole(2) ||
                !whole(3)) {
                fail(origin, where + ": \"roi\" must be [x, y, width, height] in whole pixels");
            }
            const cv::Rect r(roi[0].get<int>(), roi[1].get<int>(), roi[2].get<int>(),
                             roi[3].get<int>());
            if (r.width < 1 || r.height < 1 || r.x < 0 || r.y < 0 ||
                // 64-bit sums: huge numbers in a manifest must not overflow.
                std::int64_t{r.x} + r.width > m.imageSize.width ||
                std::int64_t{r.y} + r.height > m.imageSize.height) {
                fail(origin, where + ": \"roi\" " + describe(r) + " is not inside the " +
                                 std::to_string(m.imageSize.width) + "x" +
                                 std::to_string(m.imageSize.height) + " image");
            }
            frame.roi = r;
        }
        // Frames of one camera with the same LEDs lit are successive exposures of that
        // state: they must cover the same part of the sensor to be averaged.
        const auto same = m.find(frame.camera, frame.lit);
        if (!same.empty() && m.region(*same.front()) != m.region(frame)) {
            fail(origin, where + ": region " + describe(m.region(frame)) + " differs from " +
                             describe(m.region(*same.front())) + " of the earlier exposure \"" +
                             same.front()->file + "\" of the same state");
        }
        m.frames.push_back(frame);
    }
    // A lit frame is compared with the all-off frame over its own region.
    for (size_t i = 0; i < m.frames.size(); ++i) {
        const Frame& f = m.frames[i];
        const auto off = m.find(f.camera, {});
        if (f.lit.empty() || off.empty()) {
            continue;
        }
        const cv::Rect offRegion = m.region(*off.front());
        if ((m.region(f) & offRegion) != m.region(f)) {
            fail(origin, "frames[" + std::to_string(i) + "]: region " + describe(m.region(f)) +
                             " is not inside the region " + describe(offRegion) + " of the " +
                             toString(f.camera) + " all-off frame");
        }
    }
    if (doc.contains("truth")) {
        if (!doc["truth"].is_object()) {
            fail(origin, "\"truth\" must be an object");
        }
        m.truth = doc["truth"];
    }
    return m;
}

Manifest readManifest(const std::filesystem::path& dir) {
    const auto file = dir / kManifestName;
    std::string text;
    try {
        text = rosa::readFile(file);
    } catch (const std::exception& e) {
        throw CaptureError(e.what());
    }
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        fail(file.string(), std::string("not JSON: ") + e.what());
    }
    Manifest m = manifestFromJson(doc, file.string());
    for (const auto& f : m.frames) {
        if (!std::filesystem::is_regular_file(dir / f.file)) {
            fail((dir / f.file).string(),
                 std::string("image listed in ") + kManifestName + " is missing");
        }
    }
    return m;
}

cv::Mat loadFrame(const std::filesystem::path& dir, const Manifest& m, const Frame& frame) {
    const auto file = dir / frame.file;
    const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
        fail(file.string(), "missing or not a readable image");
    }
    const cv::Size expected = m.region(frame).size();
    if (image.size() != expected) {
        fail(file.string(), "image is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + ", the manifest says " +
                                std::to_string(expected.width) + "x" +
                                std::to_string(expected.height) + (frame.roi ? " (its roi)" : ""));
    }
    return image;
}

Exposures CaptureSet::exposures(Camera camera, const std::vector<Led>& lit) const {
    Exposures out;
    for (const Frame* f : manifest.find(camera, lit)) {
        out.images.push_back(images.at(static_cast<size_t>(f - manifest.frames.data())));
        out.region = manifest.region(*f);
    }
    return out;
}

CaptureSet readCaptureSet(const std::filesystem::path& dir) {
    CaptureSet set;
    set.manifest = readManifest(dir);
    for (const auto& f : set.manifest.frames) {
        set.images.push_back(loadFrame(dir, set.manifest, f));
    }
    return set;
}

void writeCaptureSet(const std::filesystem::path& dir, const CaptureSet& set) {
    const std::string origin = dir.string();
    if (set.images.size() != set.manifest.frames.size()) {
        fail(origin, "the set has " + std::to_string(set.images.size()) + " images for " +
                         std::to_string(set.manifest.frames.size()) + " frames");
    }
    // Round-trip the manifest through the reader's checks before writing anything.
    manifestFromJson(toJson(set.manifest), origin);
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_empty(dir, ec)) {
        fail(origin, "folder exists and is not empty; refusing to overwrite a capture set");
    }
    std::filesystem::create_directories(dir, ec);
    if (ec) {
        fail(origin, "cannot create the folder: " + ec.message());
    }
    try {
        for (size_t i = 0; i < set.images.size(); ++i) {
            const cv::Mat& image = set.images[i];
            const auto& frame = set.manifest.frames[i];
            if (image.type() != CV_8UC1 || image.size() != set.manifest.region(frame).size()) {
                fail((dir / frame.file).string(),
                     "image must be 8-bit grey of the manifest's size (its roi's, if it has one)");
            }
            std::vector<uchar> png;
            cv::imencode(".png", image, png,
                         {cv::IMWRITE_PNG_COMPRESSION, 9, cv::IMWRITE_PNG_STRATEGY,
                          cv::IMWRITE_PNG_STRATEGY_FILTERED});
            rosa::writeFileAtomically(
                dir / frame.file,
                std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
        }
        rosa::writeFileAtomically(dir / kManifestName, toJson(set.manifest).dump(2) + "\n");
    } catch (const rosa::FileExistsError& e) {
        throw CaptureError(e.what());
    }
}

}  // namespace rosa::capture
