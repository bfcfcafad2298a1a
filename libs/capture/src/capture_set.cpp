#include "rosa/capture/capture_set.h"

#include "rosa/core/atomic_file.h"
#include "rosa/core/bounded_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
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

// How deep `value` nests (a scalar: 0), without recursion; stops counting past `limit`.
std::size_t jsonNesting(const nlohmann::json& value, std::size_t limit) {
    std::vector<std::pair<const nlohmann::json*, std::size_t>> todo{{&value, 0}};
    std::size_t deepest = 0;
    while (!todo.empty()) {
        const auto [node, depth] = todo.back();
        todo.pop_back();
        if (!node->is_structured())
            continue;
        deepest = std::max(deepest, depth + 1);
        if (deepest > limit)
            return deepest;
        for (const auto& child : *node)
            todo.emplace_back(&child, depth + 1);
    }
    return deepest;
}

// Width and height from an image file's header, or an error text. PNG: the IHDR chunk
// that must follow the signature; PGM: "P5 width height maxval".
struct HeaderSize {
    int width = 0, height = 0;
    // What the decoder will allocate for it (cv::IMREAD_UNCHANGED): width x height x
    // channels x bytes per sample, from the header's bit depth and colour type.
    std::uint64_t decodedBytes = 0;
    std::string error;
};

HeaderSize headerSize(const std::string& bytes) {
    HeaderSize h;
    static const std::string kPng("\x89PNG\r\n\x1a\n", 8);
    if (bytes.compare(0, kPng.size(), kPng) == 0) {
        if (bytes.size() < 26 || bytes.compare(12, 4, "IHDR") != 0) {
            h.error = "a PNG file without its IHDR header";
            return h;
        }
        const auto be32 = [&bytes](std::size_t at) {
            std::uint32_t v = 0;
            for (std::size_t i = 0; i < 4; ++i)
                v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
            return v;
        };
        const std::uint32_t w = be32(16), hh = be32(20);
        if (w > static_cast<std::uint32_t>(kMaxImageSide) ||
            hh > static_cast<std::uint32_t>(kMaxImageSide)) {
            h.error = "its header says " + std::to_string(w) + "x" + std::to_string(hh) +
                      " pixels, more than the limit of " + std::to_string(kMaxImageSide) +
                      " per side";
            return h;
        }
        h.width = static_cast<int>(w);
        h.height = static_cast<int>(hh);
        // Bit depth and colour type (PNG 11.2.2): grey 1 channel; RGB, and a palette,
        // decode to 3 (4 with transparency); grey+alpha and RGBA to 4. 16-bit: 2 bytes.
        const int depth = static_cast<unsigned char>(bytes[24]);
        const int colour = static_cast<unsigned char>(bytes[25]);
        const std::uint64_t channels = colour == 0 ? 1 : 4;  // the most a type decodes to
        h.decodedBytes = std::uint64_t{w} * hh * channels * (depth == 16 ? 2 : 1);
        return h;
    }
    if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] == '5') {
        // Three whitespace-separated numbers, comments (#...) allowed between them.
        std::size_t i = 2;
        long numbers[3] = {0, 0, 0};
        for (long& n : numbers) {
            for (;;) {
                while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i])))
                    ++i;
                if (i < bytes.size() && bytes[i] == '#') {
                    while (i < bytes.size() && bytes[i] != '\n')
                        ++i;
                    continue;
                }
                break;
            }
            const std::size_t first = i;
            while (i < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[i])) &&
                   i - first < 9)
                n = n * 10 + (bytes[i++] - '0');
            if (i == first ||
                (i < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[i])))) {
                h.error = "a PGM file whose header is not \"P5 width height maxval\"";
                return h;
            }
        }
        if (numbers[0] > kMaxImageSide || numbers[1] > kMaxImageSide) {
            h.error = "its header says " + std::to_string(numbers[0]) + "x" +
                      std::to_string(numbers[1]) + " pixels, more than the limit of " +
                      std::to_string(kMaxImageSide) + " per side";
            return h;
        }
        h.width = static_cast<int>(numbers[0]);
        h.height = static_cast<int>(numbers[1]);
        h.decodedBytes = static_cast<std::uint64_t>(numbers[0]) *
                         static_cast<std::uint64_t>(numbers[1]) * (numbers[2] > 255 ? 2 : 1);
        return h;
    }
    h.error =
        "not a PNG or binary PGM file (the only formats whose size is checked before "
        "decoding)";
    return h;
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
    // What loads is written back (and compared) by recursive code: bound the depth.
    const std::size_t nesting = jsonNesting(doc, kMaxManifestNesting);
    if (nesting > kMaxManifestNesting) {
        fail(origin, "nested more than " + std::to_string(kMaxManifestNesting) +
                         " levels deep (a manifest nests 6)");
    }
    if (!doc.contains("format") || doc["format"] != kFormat) {
        fail(origin, std::string("\"format\" must be \"") + kFormat + "\"");
    }
    const auto& size = doc.value("image_size", nlohmann::json());
    if (!size.is_array() || size.size() != 2 || !size[0].is_number_integer() ||
        !size[1].is_number_integer() || size[0].get<std::int64_t>() < 1 ||
        size[1].get<std::int64_t>() < 1 || size[0].get<std::int64_t>() > kMaxImageSide ||
        size[1].get<std::int64_t>() > kMaxImageSide) {
        fail(origin, "\"image_size\" must be [width, height] in whole pixels, 1 to " +
                         std::to_string(kMaxImageSide) + " each");
    }
    m.imageSize = cv::Size(size[0].get<int>(), size[1].get<int>());
    const auto& ptu = doc.value("ptu", nlohmann::json());
    if (!ptu.is_object() || !ptu.contains("pan_deg") || !ptu.contains("tilt_deg") ||
        !ptu["pan_deg"].is_number() || !ptu["tilt_deg"].is_number()) {
        fail(origin, "\"ptu\" must hold the numbers \"pan_deg\" and \"tilt_deg\"");
    }
    m.panDeg = ptu["pan_deg"].get<double>();
    m.tiltDeg = ptu["tilt_deg"].get<double>();
    if (!std::isfinite(m.panDeg) || std::fabs(m.panDeg) > kMaxPanDeg) {
        fail(origin, "\"ptu\".\"pan_deg\" " + nlohmann::json(m.panDeg).dump() +
                         " is not an angle a PTU reports (-" +
                         std::to_string(static_cast<int>(kMaxPanDeg)) + " to " +
                         std::to_string(static_cast<int>(kMaxPanDeg)) + " degrees)");
    }
    if (!std::isfinite(m.tiltDeg) || std::fabs(m.tiltDeg) > kMaxTiltDeg) {
        fail(origin, "\"ptu\".\"tilt_deg\" " + nlohmann::json(m.tiltDeg).dump() +
                         " is not an angle a PTU reports (-" +
                         std::to_string(static_cast<int>(kMaxTiltDeg)) + " to " +
                         std::to_string(static_cast<int>(kMaxTiltDeg)) + " degrees)");
    }
    const auto& frames = doc.value("frames", nlohmann::json());
    if (!frames.is_array()) {
        fail(origin, "\"frames\" must be a list");
    }
    if (frames.size() > kMaxFrames) {
        fail(origin, "\"frames\" lists " + std::to_string(frames.size()) +
                         " frames, more than the limit of " + std::to_string(kMaxFrames));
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
                const Led parsed = parseLedName(led.get<std::string>());
                if (std::find(frame.lit.begin(), frame.lit.end(), parsed) != frame.lit.end()) {
                    throw std::invalid_argument("LED \"" + led.get<std::string>() +
                                                "\" listed twice in \"lit\"");
                }
                frame.lit.push_back(parsed);
            }
        } catch (const std::invalid_argument& e) {
            fail(origin, where + ": " + e.what());
        }
        frame.file = f["file"].get<std::string>();
        const std::filesystem::path file(frame.file);
        const bool control = std::any_of(frame.file.begin(), frame.file.end(), [](char c) {
            return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
        });
        // A NUL would end the name the system opens early ("left\u0000x" opens "left").
        if (frame.file.empty() || control || file.is_absolute() || file.has_parent_path() ||
            frame.file == "." || frame.file == "..") {
            fail(origin, where +
                             ": \"file\" must be a plain file name in the set's folder (no "
                             "path, no control characters)");
        }
        if (!files.insert(frame.file).second) {
            fail(origin, where + ": file \"" + frame.file + "\" listed twice");
        }
        if (f.contains("roi")) {
            const auto& roi = f["roi"];
            // Whole numbers within the image's side limit, checked before they are narrowed
            // to int (4294967301 must not become 5).
            const auto whole = [&roi](size_t k) {
                return roi[k].is_number_integer() &&
                       (!roi[k].is_number_unsigned() ||
                        roi[k].get<std::uint64_t>() <=
                            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()));
            };
            if (!roi.is_array() || roi.size() != 4 || !whole(0) || !whole(1) || !whole(2) ||
                !whole(3)) {
                fail(origin, where + ": \"roi\" must be [x, y, width, height] in whole pixels");
            }
            std::int64_t v[4];
            for (size_t k = 0; k < 4; ++k)
                v[k] = roi[k].get<std::int64_t>();
            const auto inside = [&](std::int64_t at, std::int64_t extent, int side) {
                return at >= 0 && extent >= 1 && at <= side && extent <= side &&
                       at + extent <= side;
            };
            if (!inside(v[0], v[2], m.imageSize.width) || !inside(v[1], v[3], m.imageSize.height)) {
                fail(origin, where + ": \"roi\" [" + std::to_string(v[0]) + ", " +
                                 std::to_string(v[1]) + ", " + std::to_string(v[2]) + ", " +
                                 std::to_string(v[3]) + "] is not inside the " +
                                 std::to_string(m.imageSize.width) + "x" +
                                 std::to_string(m.imageSize.height) + " image");
            }
            frame.roi = cv::Rect(static_cast<int>(v[0]), static_cast<int>(v[1]),
                                 static_cast<int>(v[2]), static_cast<int>(v[3]));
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
        text = rosa::readBoundedFile(file, rosa::kMaxManifestBytes);
    } catch (const std::exception& e) {
        throw CaptureError(e.what());
    }
    if (rosa::bracketNesting(text, true) > kMaxManifestNesting) {
        fail(file.string(), "nested more than " + std::to_string(kMaxManifestNesting) +
                                " levels deep (a manifest nests 6)");
    }
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        fail(file.string(), std::string("not JSON: ") + e.what());
    }
    Manifest m = manifestFromJson(doc, file.string());
    for (const auto& f : m.frames) {
        std::error_code ec;
        const auto status = std::filesystem::status(dir / f.file, ec);
        if (!std::filesystem::exists(status)) {
            fail((dir / f.file).string(),
                 std::string("image listed in ") + kManifestName + " is missing");
        }
        if (!std::filesystem::is_regular_file(status)) {
            fail((dir / f.file).string(), std::string("image listed in ") + kManifestName +
                                              " is not a regular file; refused without reading");
        }
    }
    return m;
}

namespace {

std::string readFrameFile(const std::filesystem::path& file) {
    try {
        return rosa::readBoundedFile(file, rosa::kMaxImageFileBytes);
    } catch (const std::exception& e) {
        throw CaptureError(e.what());
    }
}

// The header of a frame file checked against the manifest (size, side limit), before
// anything is decoded.
HeaderSize checkedHeader(const std::filesystem::path& file, const std::string& bytes,
                         const Manifest& m, const Frame& frame) {
    const HeaderSize header = headerSize(bytes);
    if (!header.error.empty()) {
        fail(file.string(), header.error);
    }
    const cv::Size expected = m.region(frame).size();
    if (cv::Size(header.width, header.height) != expected) {
        fail(file.string(), "image is " + std::to_string(header.width) + "x" +
                                std::to_string(header.height) + ", the manifest says " +
                                std::to_string(expected.width) + "x" +
                                std::to_string(expected.height) + (frame.roi ? " (its roi)" : ""));
    }
    return header;
}

std::string mib(std::uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
    return text;
}

// Decodes `bytes` (already read from `file`), whose decoded size may be at most `budget`.
cv::Mat decodeFrame(const std::filesystem::path& file, const std::string& bytes, const Manifest& m,
                    const Frame& frame, std::uint64_t budget, std::vector<std::string>* notes) {
    const HeaderSize header = checkedHeader(file, bytes, m, frame);
    if (header.decodedBytes > budget) {
        fail(file.string(), "would decode to " + mib(header.decodedBytes) + ", more than the " +
                                mib(budget) + " left of a set's limit of " +
                                mib(kMaxSetDecodedBytes) + "; not decoded");
    }
    const cv::Size expected = m.region(frame).size();
    cv::Mat image;
    try {
        image = cv::imdecode(
            cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
            cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        fail(file.string(), "not a readable image: " + e.err);
    }
    if (image.empty()) {
        fail(file.string(), "not a readable image");
    }
    if (image.size() != expected) {
        fail(file.string(), "image is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + ", the manifest says " +
                                std::to_string(expected.width) + "x" +
                                std::to_string(expected.height) + (frame.roi ? " (its roi)" : ""));
    }
    std::string converted;
    if (image.depth() == CV_16U) {
        image.convertTo(image, CV_8U, 1.0 / 257.0);
        converted = "16-bit";
    } else if (image.depth() != CV_8U) {
        fail(file.string(), "pixels are neither 8-bit nor 16-bit");
    }
    if (image.channels() == 3 || image.channels() == 4) {
        cv::cvtColor(image, image,
                     image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
        converted += converted.empty() ? "colour" : " colour";
    } else if (image.channels() != 1) {
        fail(file.string(), "has " + std::to_string(image.channels()) + " channels");
    }
    if (!converted.empty() && notes != nullptr) {
        notes->push_back(file.string() + ": " + converted +
                         " frame converted to 8-bit grey (a capture set holds 8-bit grey)");
    }
    return image;
}

}  // namespace

cv::Mat loadFrame(const std::filesystem::path& dir, const Manifest& m, const Frame& frame,
                  std::vector<std::string>* notes) {
    const auto file = dir / frame.file;
    return decodeFrame(file, readFrameFile(file), m, frame, kMaxSetDecodedBytes, notes);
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
    const auto manifestFile = (dir / kManifestName).string();
    // 1. The files' sizes together, before one is read.
    std::uint64_t fileBytes = 0;
    for (const auto& f : set.manifest.frames) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(dir / f.file, ec);
        if (ec) {
            fail((dir / f.file).string(), "cannot read its size: " + ec.message());
        }
        fileBytes += size;
    }
    if (fileBytes > kMaxSetFileBytes) {
        fail(manifestFile, "its " + std::to_string(set.manifest.frames.size()) +
                               " frame files hold " + mib(fileBytes) +
                               ", more than a set's limit of " + mib(kMaxSetFileBytes) +
                               "; nothing was decoded");
    }
    // 2. Every header against the manifest, and what decoding them all would take, before a
    //    byte of pixels is decoded.
    std::uint64_t decoded = 0;
    for (const auto& f : set.manifest.frames) {
        const auto file = dir / f.file;
        decoded += checkedHeader(file, readFrameFile(file), set.manifest, f).decodedBytes;
    }
    if (decoded > kMaxSetDecodedBytes) {
        fail(manifestFile, "its " + std::to_string(set.manifest.frames.size()) + " frames of " +
                               std::to_string(set.manifest.imageSize.width) + "x" +
                               std::to_string(set.manifest.imageSize.height) + " would decode to " +
                               mib(decoded) + ", more than a set's limit of " +
                               mib(kMaxSetDecodedBytes) + "; nothing was decoded");
    }
    // 3. Decode, each frame within what is left of the limit (a file replaced since step 2
    //    is checked again).
    std::uint64_t used = 0;
    for (const auto& f : set.manifest.frames) {
        const auto file = dir / f.file;
        const std::string bytes = readFrameFile(file);
        set.images.push_back(
            decodeFrame(file, bytes, set.manifest, f, kMaxSetDecodedBytes - used, &set.notes));
        used += headerSize(bytes).decodedBytes;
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
