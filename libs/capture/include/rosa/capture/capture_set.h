#pragma once
// Capture sets: a folder of 8-bit PNG frames and the manifest capture.json
// ("rosa-capture/1", docs/capture-format.md).

#include "rosa/core/led.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rosa::capture {

// Any problem with a capture set; the message names the file and what was wrong.
class CaptureError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

enum class Camera { Left, Right };

inline constexpr const char* kManifestName = "capture.json";
inline constexpr const char* kFormat = "rosa-capture/1";

// Input bounds (docs/capture-format.md, docs/threat-model.md). capture.json is a regular
// file of at most rosa::kMaxManifestBytes (4 MiB), nested at most kMaxManifestNesting deep;
// a frame file is a regular file of at most rosa::kMaxImageFileBytes (64 MiB) whose header
// (PNG IHDR or PGM) is checked against the manifest's size before anything is decoded.
inline constexpr std::size_t kMaxManifestNesting = 32;
inline constexpr int kMaxImageSide = 8192;  // pixels, each of width and height
// A set as a whole (readCaptureSet), checked before a byte of pixels is decoded: at most
// kMaxFrames frames (8 LED states x 2 cameras x 64 exposures), their files at most
// kMaxSetFileBytes together, and what decoding them takes (from each header: width x height
// x channels x bytes per sample) at most kMaxSetDecodedBytes together. The largest set the
// suite writes (640x480, 4 states, 2 cameras, 64 exposures) decodes to 150 MiB.
inline constexpr std::size_t kMaxFrames = 1024;
inline constexpr std::uint64_t kMaxSetFileBytes = std::uint64_t{256} << 20;
inline constexpr std::uint64_t kMaxSetDecodedBytes = std::uint64_t{256} << 20;
// The PTU angles a manifest may hold: a pan-tilt head's geometry (finite, a half turn of
// pan either way, tilt no further than straight up or down).
inline constexpr double kMaxPanDeg = 180.0;
inline constexpr double kMaxTiltDeg = 90.0;

const char* toString(Camera camera);
Camera cameraFromString(const std::string& name);  // throws std::invalid_argument

struct Frame {
    Camera camera = Camera::Left;
    std::vector<Led> lit;  // empty: the all-off background frame
    std::string file;      // relative to the set's folder
    // The part of the sensor the file holds (a crop around where the LED is expected);
    // absent: the whole image.
    std::optional<cv::Rect> roi;
};

struct Manifest {
    cv::Size imageSize{640, 480};
    double panDeg = 0;
    double tiltDeg = 0;
    std::vector<Frame> frames;
    std::optional<nlohmann::json> truth;  // what a simulator knew (optional)

    // The frames of `camera` with exactly `lit` lit, in order: successive exposures of one
    // state (empty if there are none).
    std::vector<const Frame*> find(Camera camera, const std::vector<Led>& lit) const;
    // The part of the sensor `frame` covers: its roi, or the whole image.
    cv::Rect region(const Frame& frame) const;
    // LEDs that have a lit frame in both cameras, in kAllLeds order.
    std::vector<Led> ledsCaptured() const;
};

nlohmann::json toJson(const Manifest& manifest);
// `origin` names the file in errors.
Manifest manifestFromJson(const nlohmann::json& doc, const std::string& origin);

// Reads dir/capture.json and checks every listed image exists. Throws CaptureError.
Manifest readManifest(const std::filesystem::path& dir);
// Loads one frame as 8-bit grey, checking its size against the manifest (its roi's size
// when it has one) from the file's header first, and what it decodes to against
// kMaxSetDecodedBytes. A 16-bit or colour frame is converted
// (16-bit: scaled to 0..255; colour: OpenCV's grey weights) and a note saying so is appended
// to `notes` when given.
cv::Mat loadFrame(const std::filesystem::path& dir, const Manifest& manifest, const Frame& frame,
                  std::vector<std::string>* notes = nullptr);

// The exposures of one state of one camera: images of the same sensor region.
struct Exposures {
    std::vector<cv::Mat> images;  // shallow copies (cv::Mat shares the pixels)
    cv::Rect region;              // where they sit on the sensor

    bool empty() const { return images.empty(); }
};

// A set with its frames in memory: images[i] belongs to manifest.frames[i].
struct CaptureSet {
    Manifest manifest;
    std::vector<cv::Mat> images;
    std::vector<std::string> notes;  // what readCaptureSet converted (16-bit, colour frames)

    Exposures exposures(Camera camera, const std::vector<Led>& lit) const;
};

// Reads the manifest, then checks the set's totals (kMaxSetFileBytes, every header against
// the manifest, kMaxSetDecodedBytes) before decoding any frame. Throws CaptureError.
CaptureSet readCaptureSet(const std::filesystem::path& dir);

// Writes the set into `dir`, which must not exist yet or be empty (never overwrites a set).
// Every file is written atomically, the manifest last, so a reader never sees a manifest
// whose images are missing. Throws CaptureError.
void writeCaptureSet(const std::filesystem::path& dir, const CaptureSet& set);

}  // namespace rosa::capture
