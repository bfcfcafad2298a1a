#include "rosa/capture/capture_set.h"

#include "rosa/core/atomic_file.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <set>

namespace rosa::capture {

const char* toString(Camera camera) {
    return camera == Camera::Left ? "left" : "right";
}

const char* toString(Led led) {
    switch (led) {
        case Led::Rear:
            return "rear";
        case Led::Middle:
            return "middle";
        case Led::Front:
            return "front";
    }
    return "?";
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

Led ledFromString(const std::string& name) {
    for (Led led : kAllLeds) {
        if (name == toString(led)) {
            return led;
        }
    }
    throw std::invalid_argument("unknown LED '" + name + "' (rear, middle or front)");
}

double ledOffsetMm(Led led) {
    switch (led) {
        case Led::Rear:
            return -80.0;
        case Led::Middle:
            return 0.0;
        case Led::Front:
            return 170.0;
    }
    return 0.0;
}

namespace {

bool sameLeds(std::vector<Led> a, std::vector<Led> b) {
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    return a == b;
}

[[noreturn]] void fail(const std::string& origin, const std::string& why) {
    throw CaptureError(origin + ": " + why);
}

}  // namespace

const Frame* Manifest::find(Camera camera, const std::vector<Led>& lit) const {
    for (const auto& f : frames) {
        if (f.camera == camera && sameLeds(f.lit, lit)) {
            return &f;
        }
    }
    return nullptr;
}

std::vector<Led> Manifest::ledsCaptured() const {
    std::vector<Led> out;
    for (Led led : kAllLeds) {
        if (find(Camera::Left, {led}) && find(Camera::Right, {led})) {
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
            lit.push_back(toString(led));
        }
        frames.push_back({{"camera", toString(f.camera)}, {"lit", lit}, {"file", f.file}});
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
                frame.lit.push_back(ledFromString(led.get<std::string>()));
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
        if (m.find(frame.camera, frame.lit)) {
            fail(origin,
                 where + ": a second " + toString(frame.camera) + " frame with the same LEDs lit");
        }
        m.frames.push_back(frame);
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
    if (image.size() != m.imageSize) {
        fail(file.string(), "image is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + ", the manifest says " +
                                std::to_string(m.imageSize.width) + "x" +
                                std::to_string(m.imageSize.height));
    }
    return image;
}

const cv::Mat* CaptureSet::image(Camera camera, const std::vector<Led>& lit) const {
    const Frame* f = manifest.find(camera, lit);
    if (!f) {
        return nullptr;
    }
    return &images[static_cast<size_t>(f - manifest.frames.data())];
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
            if (image.type() != CV_8UC1 || image.size() != set.manifest.imageSize) {
                fail((dir / frame.file).string(),
                     "image must be 8-bit grey of the manifest's size");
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
