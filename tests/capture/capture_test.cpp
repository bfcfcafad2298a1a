#include "rosa/capture/capture_set.h"
#include "rosa/core/atomic_file.h"
#include "rosa/core/bounded_file.h"
#include "rosa/testing/paths.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdint>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

using namespace rosa::capture;
using rosa::Led;
using rosa::testing::TempDir;

namespace {

CaptureSet smallSet() {
    CaptureSet s;
    s.manifest.imageSize = {32, 24};
    s.manifest.panDeg = 0;
    s.manifest.tiltDeg = -30;
    s.manifest.frames = {{Camera::Left, {}, "left-off.png", std::nullopt},
                         {Camera::Right, {}, "right-off.png", std::nullopt},
                         {Camera::Left, {Led::Middle}, "left-middle.png", std::nullopt},
                         {Camera::Right, {Led::Middle}, "right-middle.png", std::nullopt}};
    for (int i = 0; i < 4; ++i) {
        s.images.emplace_back(24, 32, CV_8U, cv::Scalar(10 * i));
    }
    s.manifest.truth = nlohmann::json{{"seed", 7}};
    return s;
}

void writeText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream(file) << text;
}

void expectReadError(const std::filesystem::path& dir, const std::string& file,
                     const std::string& words) {
    try {
        readCaptureSet(dir);
        ADD_FAILURE() << "no error";
    } catch (const CaptureError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(file), std::string::npos) << what;
        EXPECT_NE(what.find(words), std::string::npos) << what;
    }
}

}  // namespace

TEST(CaptureSet, WriteReadRoundTrip) {
    TempDir tmp;
    const auto dir = tmp.path() / "set";
    writeCaptureSet(dir, smallSet());
    const CaptureSet back = readCaptureSet(dir);
    EXPECT_EQ(back.manifest.imageSize, cv::Size(32, 24));
    EXPECT_EQ(back.manifest.tiltDeg, -30);
    ASSERT_EQ(back.manifest.frames.size(), 4u);
    EXPECT_EQ(back.manifest.frames[2].lit, std::vector<Led>{Led::Middle});
    EXPECT_EQ(back.manifest.truth->at("seed"), 7);
    EXPECT_EQ(back.exposures(Camera::Right, {Led::Middle}).images.at(0).at<uint8_t>(3, 3), 30);
    EXPECT_EQ(back.manifest.ledsCaptured(), std::vector<Led>{Led::Middle});
    // The manifest is the issue's format, field for field.
    const auto doc = nlohmann::json::parse(rosa::readFile(dir / "capture.json"));
    EXPECT_EQ(doc["format"], "rosa-capture/1");
    EXPECT_EQ(doc["image_size"], nlohmann::json({32, 24}));
    EXPECT_EQ(doc["ptu"]["tilt_deg"], -30.0);
    EXPECT_EQ(
        doc["frames"][2],
        nlohmann::json({{"camera", "left"}, {"lit", {"middle"}}, {"file", "left-middle.png"}}));
}

TEST(CaptureSet, RefusesToOverwriteASet) {
    TempDir tmp;
    const auto dir = tmp.path() / "set";
    writeCaptureSet(dir, smallSet());
    EXPECT_THROW(writeCaptureSet(dir, smallSet()), CaptureError);
    // An empty folder is fine.
    std::filesystem::create_directories(tmp.path() / "empty");
    EXPECT_NO_THROW(writeCaptureSet(tmp.path() / "empty", smallSet()));
}

TEST(CaptureSet, MissingImageNamesTheFile) {
    TempDir tmp;
    writeCaptureSet(tmp.path() / "s", smallSet());
    std::filesystem::remove(tmp.path() / "s" / "right-middle.png");
    expectReadError(tmp.path() / "s", "right-middle.png", "missing");
}

TEST(CaptureSet, WrongImageSizeNamesTheFile) {
    TempDir tmp;
    writeCaptureSet(tmp.path() / "s", smallSet());
    std::filesystem::copy_file(tmp.path() / "s" / "left-off.png", tmp.path() / "keep.png");
    auto doc = nlohmann::json::parse(rosa::readFile(tmp.path() / "s" / "capture.json"));
    doc["image_size"] = {64, 48};
    writeText(tmp.path() / "s" / "capture.json", doc.dump());
    expectReadError(tmp.path() / "s", "left-off.png", "32x24");
}

namespace {

// A written set whose manifest a test edits, expecting each edit to be refused.
struct EditedManifest {
    TempDir tmp;
    std::filesystem::path manifest;
    nlohmann::json good;

    explicit EditedManifest(const CaptureSet& set) {
        writeCaptureSet(tmp.path() / "s", set);
        manifest = tmp.path() / "s" / "capture.json";
        good = nlohmann::json::parse(rosa::readFile(manifest));
    }
    void expectRefused(const std::string& text, const std::string& file, const std::string& words) {
        writeText(manifest, text);
        expectReadError(tmp.path() / "s", file, words);
    }
};

}  // namespace

TEST(CaptureSet, MalformedManifestsNameTheManifest) {
    EditedManifest m(smallSet());
    const auto& good = m.good;
    const auto check = [&](const nlohmann::json& doc, const std::string& words) {
        m.expectRefused(doc.dump(), "capture.json", words);
    };
    m.expectRefused("{ not json", "capture.json", "not JSON");
    auto d = good;
    d["format"] = "rosa-capture/2";
    check(d, "format");
    d = good;
    d.erase("ptu");
    check(d, "ptu");
    d = good;
    d["image_size"] = {640};
    check(d, "image_size");
    d = good;
    d["frames"][2]["lit"] = {"top"};
    check(d, "unknown LED \"top\"");
    d = good;
    d["frames"][1]["camera"] = "centre";
    check(d, "unknown camera");
    d = good;
    d["frames"][3]["file"] = "../escape.png";
    check(d, "plain file name");
    d = good;
    d["frames"][3] = good["frames"][2];
    check(d, "listed twice");
    d = good;
    d["frames"][2]["roi"] = {1, 2, 3};
    check(d, "\"roi\" must be [x, y, width, height]");
    d = good;
    d["frames"][2]["roi"] = {30, 2, 4, 4};
    check(d, "[30, 2, 4, 4] is not inside the 32x24 image");
    d = good;
    d["frames"][2]["roi"] = {0, 0, 0, 4};
    check(d, "not inside");
    d = good;
    d["frames"][2]["roi"] = {2147483000, 0, 2000, 4};  // x + width overflows an int
    check(d, "not inside");
    d = good;
    d["truth"] = 3;
    check(d, "truth");
}

TEST(CaptureSet, NoManifest) {
    TempDir tmp;
    expectReadError(tmp.path(), "capture.json", "");
}

namespace {

// Several exposures of a state and cropped regions (compact recordings).
CaptureSet croppedSetWithExposures() {
    CaptureSet s;
    s.manifest.imageSize = {32, 24};
    const cv::Rect offBox(4, 2, 20, 16), ledBox(8, 4, 10, 8);
    for (int k = 1; k <= 2; ++k) {
        for (Camera camera : {Camera::Left, Camera::Right}) {
            const std::string name = std::string(toString(camera)) + "-off-" + std::to_string(k);
            s.manifest.frames.push_back({camera, {}, name + ".png", offBox});
            s.images.emplace_back(offBox.size(), CV_8U, cv::Scalar(10 + k));
        }
    }
    for (int k = 1; k <= 2; ++k) {
        for (Camera camera : {Camera::Left, Camera::Right}) {
            const std::string name = std::string(toString(camera)) + "-middle-" + std::to_string(k);
            s.manifest.frames.push_back({camera, {Led::Middle}, name + ".png", ledBox});
            s.images.emplace_back(ledBox.size(), CV_8U, cv::Scalar(100 + k));
        }
    }
    return s;
}

}  // namespace

TEST(CaptureSet, ExposuresAndRegionsRoundTrip) {
    TempDir tmp;
    const auto dir = tmp.path() / "set";
    writeCaptureSet(dir, croppedSetWithExposures());
    const CaptureSet back = readCaptureSet(dir);
    const Exposures lit = back.exposures(Camera::Right, {Led::Middle});
    ASSERT_EQ(lit.images.size(), 2u);
    EXPECT_EQ(lit.region, cv::Rect(8, 4, 10, 8));
    EXPECT_EQ(lit.images[1].size(), cv::Size(10, 8));
    EXPECT_EQ(lit.images[1].at<uint8_t>(0, 0), 102);
    EXPECT_EQ(back.exposures(Camera::Left, {}).region, cv::Rect(4, 2, 20, 16));
    EXPECT_TRUE(back.exposures(Camera::Left, {Led::Front}).empty());
    const auto doc = nlohmann::json::parse(rosa::readFile(dir / "capture.json"));
    EXPECT_EQ(doc["frames"][4]["roi"], nlohmann::json({8, 4, 10, 8}));
    EXPECT_FALSE(smallSet().manifest.frames[0].roi.has_value());
}

TEST(CaptureSet, RegionErrorsNameTheFrame) {
    EditedManifest m(croppedSetWithExposures());
    const auto& good = m.good;
    const auto check = [&](const nlohmann::json& doc, const std::string& words) {
        m.expectRefused(doc.dump(), "frames[", words);
    };
    auto d = good;
    d["frames"][6]["roi"] = {9, 4, 10, 8};  // the second left exposure moved
    check(d, "differs from [8, 4, 10, 8] of the earlier exposure \"left-middle-1.png\"");
    d = good;
    for (int i : {4, 6}) {
        d["frames"][i]["roi"] = {0, 0, 10, 8};  // outside the all-off box
    }
    check(d, "is not inside the region [4, 2, 20, 16] of the left all-off frame");
    // A file whose size is not its roi's.
    d = good;
    d["frames"][4]["roi"] = {8, 4, 11, 8};
    d["frames"][6]["roi"] = {8, 4, 11, 8};
    m.expectRefused(d.dump(), "left-middle-1.png", "the manifest says 11x8 (its roi)");
    // The writer checks the images against the regions too.
    CaptureSet wrong = croppedSetWithExposures();
    wrong.images[4] = cv::Mat(24, 32, CV_8U, cv::Scalar(0));
    EXPECT_THROW(writeCaptureSet(m.tmp.path() / "w", wrong), CaptureError);
    EXPECT_FALSE(std::filesystem::exists(m.tmp.path() / "w" / "capture.json"));
}

// --- issue 11: inputs that hung or crashed, frames accepted silently ---------------------

namespace {

// A manifest of one all-off frame per camera, `size` pixels.
void writeManifest(const std::filesystem::path& dir, const std::string& ptu, int width = 32,
                   int height = 24) {
    writeText(dir / kManifestName,
              R"({"format": "rosa-capture/1", "image_size": [)" + std::to_string(width) + ", " +
                  std::to_string(height) + R"(], "ptu": )" + ptu +
                  R"(, "frames": [{"camera": "left", "lit": [], "file": "left-off.png"}]})");
}

std::string readError(const std::filesystem::path& dir) {
    try {
        readCaptureSet(dir);
    } catch (const CaptureError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST(CaptureSet, ManifestAtAFifoOrADeviceIsRefusedWithoutBlocking) {
    TempDir tmp;
    ASSERT_EQ(::mkfifo((tmp.path() / kManifestName).c_str(), 0600), 0);
    EXPECT_NE(readError(tmp.path()).find("capture.json: is a FIFO"), std::string::npos);
    TempDir dev;
    std::filesystem::create_symlink("/dev/zero", dev.path() / kManifestName);
    EXPECT_NE(readError(dev.path()).find("capture.json: is a character device"), std::string::npos)
        << readError(dev.path());
    // A frame file that is a FIFO is refused too.
    TempDir frame;
    writeManifest(frame.path(), R"({"pan_deg": 0, "tilt_deg": 0})");
    ASSERT_EQ(::mkfifo((frame.path() / "left-off.png").c_str(), 0600), 0);
    EXPECT_NE(readError(frame.path())
                  .find("left-off.png: image listed in capture.json is not a regular file"),
              std::string::npos)
        << readError(frame.path());
}

TEST(CaptureSet, DeepNestingAndHugeManifestsAreRefused) {
    TempDir tmp;
    writeText(tmp.path() / kManifestName, std::string(100000, '[') + std::string(100000, ']'));
    EXPECT_NE(readError(tmp.path()).find("nested more than 32 levels"), std::string::npos)
        << readError(tmp.path());
    // A deep "truth" parsed elsewhere (the fuzz target) is refused by manifestFromJson.
    nlohmann::json deep = 1;
    for (int i = 0; i < 40; ++i)
        deep = nlohmann::json{{"x", deep}};
    nlohmann::json doc = toJson(smallSet().manifest);
    doc["truth"] = deep;
    EXPECT_THROW(manifestFromJson(doc, "deep"), CaptureError);
    TempDir big;
    writeText(big.path() / kManifestName, R"({"format": "rosa-capture/1", "pad": ")" +
                                              std::string(rosa::kMaxManifestBytes, 'x') + "\"}");
    EXPECT_NE(readError(big.path()).find("more than the limit of 4194304 bytes"), std::string::npos)
        << readError(big.path());
}

TEST(CaptureSet, PtuAnglesAreRangeChecked) {
    for (const char* ptu :
         {R"({"pan_deg": 1e308, "tilt_deg": 0})", R"({"pan_deg": 0, "tilt_deg": -1e308})",
          R"({"pan_deg": 181, "tilt_deg": 0})", R"({"pan_deg": 0, "tilt_deg": 90.5})"}) {
        TempDir tmp;
        writeManifest(tmp.path(), ptu);
        const std::string e = readError(tmp.path());
        EXPECT_NE(e.find("is not an angle a PTU reports"), std::string::npos) << ptu << ": " << e;
    }
}

TEST(CaptureSet, ImageSizeIsCheckedFromTheHeaderBeforeDecoding) {
    // A PNG signature and an IHDR that claims 20000x20000: refused from the header (the old
    // reader handed the file to the decoder).
    TempDir tmp;
    writeManifest(tmp.path(), R"({"pan_deg": 0, "tilt_deg": 0})");
    std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
    for (std::uint32_t v : {20000u, 20000u}) {
        for (int shift = 24; shift >= 0; shift -= 8)
            png.push_back(static_cast<char>((v >> shift) & 0xff));
    }
    png += std::string("\x08\x00\x00\x00\x00", 5);
    writeText(tmp.path() / "left-off.png", png);
    const std::string e = readError(tmp.path());
    EXPECT_NE(
        e.find("left-off.png: its header says 20000x20000 pixels, more than the limit of 8192"),
        std::string::npos)
        << e;
    // Within the limit but not the manifest's size: named from the header too.
    TempDir pgm;
    writeManifest(pgm.path(), R"({"pan_deg": 0, "tilt_deg": 0})");
    writeText(pgm.path() / "left-off.png", "P5\n# a comment\n4000 3000\n255\n");
    EXPECT_NE(readError(pgm.path()).find("image is 4000x3000, the manifest says 32x24"),
              std::string::npos)
        << readError(pgm.path());
    // Formats whose size cannot be read from a header are refused.
    TempDir other;
    writeManifest(other.path(), R"({"pan_deg": 0, "tilt_deg": 0})");
    writeText(other.path() / "left-off.png", "GIF89a....");
    EXPECT_NE(readError(other.path()).find("not a PNG or binary PGM file"), std::string::npos);
    // The manifest's own size is bounded.
    TempDir huge;
    writeManifest(huge.path(), R"({"pan_deg": 0, "tilt_deg": 0})", 20000, 20000);
    EXPECT_NE(readError(huge.path()).find("1 to 8192 each"), std::string::npos);
}

TEST(CaptureSet, SixteenBitAndColourFramesAreConvertedWithANote) {
    TempDir tmp;
    writeManifest(tmp.path(), R"({"pan_deg": 0, "tilt_deg": 0})");
    cv::imwrite((tmp.path() / "left-off.png").string(), cv::Mat(24, 32, CV_16U, cv::Scalar(51400)));
    CaptureSet set = readCaptureSet(tmp.path());
    ASSERT_EQ(set.notes.size(), 1u);
    EXPECT_NE(set.notes[0].find("16-bit frame converted to 8-bit grey"), std::string::npos)
        << set.notes[0];
    EXPECT_EQ(set.images[0].type(), CV_8UC1);
    EXPECT_EQ(set.images[0].at<uchar>(0, 0), 200);

    std::filesystem::remove(tmp.path() / "left-off.png");
    cv::imwrite((tmp.path() / "left-off.png").string(),
                cv::Mat(24, 32, CV_8UC3, cv::Scalar(90, 90, 90)));
    set = readCaptureSet(tmp.path());
    ASSERT_EQ(set.notes.size(), 1u);
    EXPECT_NE(set.notes[0].find("colour frame converted"), std::string::npos) << set.notes[0];
    EXPECT_EQ(set.images[0].type(), CV_8UC1);
    EXPECT_EQ(set.images[0].at<uchar>(0, 0), 90);

    // 8-bit grey needs no note.
    std::filesystem::remove(tmp.path() / "left-off.png");
    cv::imwrite((tmp.path() / "left-off.png").string(), cv::Mat(24, 32, CV_8U, cv::Scalar(7)));
    EXPECT_TRUE(readCaptureSet(tmp.path()).notes.empty());
}

namespace {

// A PNG file that is only its signature and IHDR: enough for the header check, nothing a
// decoder could decode. Whatever decodes it fails, so a refusal that names the totals proves
// nothing was decoded.
std::string pngHeaderOnly(std::uint32_t width, std::uint32_t height, int depth, int colour) {
    std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
    for (std::uint32_t v : {width, height}) {
        for (int shift = 24; shift >= 0; shift -= 8)
            png.push_back(static_cast<char>((v >> shift) & 0xff));
    }
    png.push_back(static_cast<char>(depth));
    png.push_back(static_cast<char>(colour));
    png += std::string("\0\0\0\0\0\0\0", 7);
    return png;
}

// A manifest of `count` whole frames of `side`x`side` (left/right alternating, all-off).
void writeBigSet(const std::filesystem::path& dir, int count, int side, int depth, int colour) {
    nlohmann::json frames = nlohmann::json::array();
    for (int i = 0; i < count; ++i) {
        const std::string name = "frame-" + std::to_string(i) + ".png";
        frames.push_back({{"camera", i % 2 ? "right" : "left"},
                          {"lit", nlohmann::json::array()},
                          {"file", name}});
        writeText(dir / name, pngHeaderOnly(side, side, depth, colour));
    }
    writeText(dir / kManifestName, nlohmann::json{{"format", kFormat},
                                                  {"image_size", {side, side}},
                                                  {"ptu", {{"pan_deg", 0}, {"tilt_deg", 0}}},
                                                  {"frames", frames}}
                                       .dump());
}

}  // namespace

TEST(CaptureSet, ASetsDecodedTotalIsBoundedBeforeAnythingIsDecoded) {
    // The issue's set: 128 frames of 8192x8192 (each within the side limit) would decode to
    // 8 GiB. Refused from the headers, naming the total; the old reader decoded frame by frame.
    TempDir tmp;
    writeBigSet(tmp.path(), 128, 8192, 8, 0);
    try {
        readCaptureSet(tmp.path());
        ADD_FAILURE() << "a set of 8 GiB decoded was read";
    } catch (const CaptureError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("capture.json: its 128 frames of 8192x8192 would decode to 8192.0 MiB, "
                            "more than a set's limit of 256.0 MiB; nothing was decoded"),
                  std::string::npos)
            << what;
    }
    // One frame alone over the limit: 16-bit RGBA 8192x8192 is 512 MiB, counted from the
    // IHDR's bit depth and colour type, not only its size.
    TempDir one;
    writeBigSet(one.path(), 1, 8192, 16, 6);
    try {
        readCaptureSet(one.path());
        ADD_FAILURE() << "a frame of 512 MiB decoded was read";
    } catch (const CaptureError& e) {
        EXPECT_NE(std::string(e.what()).find("would decode to 512.0 MiB"), std::string::npos)
            << e.what();
    }
    // Within the limit the header pass lets the set through to the decoder (which then
    // finds these header-only files unreadable).
    TempDir fine;
    writeBigSet(fine.path(), 4, 64, 8, 0);
    try {
        readCaptureSet(fine.path());
        ADD_FAILURE() << "a header-only PNG decoded";
    } catch (const CaptureError& e) {
        EXPECT_NE(std::string(e.what()).find("not a readable image"), std::string::npos)
            << e.what();
    }
    // More frames than a set holds, and more file bytes than a set holds, are refused too.
    TempDir many;
    writeBigSet(many.path(), static_cast<int>(kMaxFrames) + 1, 4, 8, 0);
    expectReadError(many.path(), "capture.json", "more than the limit of 1024");
}

TEST(CaptureSet, ManifestNumbersAreCheckedAfterConversion) {
    TempDir tmp;
    auto set = smallSet();
    writeCaptureSet(tmp.path() / "s", set);
    const auto manifest = tmp.path() / "s" / kManifestName;
    const auto original = nlohmann::json::parse(rosa::readFile(manifest));
    const auto rewrite = [&](const nlohmann::json& doc) {
        std::filesystem::remove(manifest);
        rosa::writeFileAtomically(manifest, doc.dump());
    };
    // 4294967297 narrowed to int is 1: it must be refused as the number it is.
    auto doc = original;
    doc["frames"][2]["roi"] = {4294967297LL, 0, 4, 4};
    rewrite(doc);
    expectReadError(tmp.path() / "s", "capture.json",
                    "\"roi\" [4294967297, 0, 4, 4] is not inside");
    doc["frames"][2]["roi"] = {0, 0, 4294967300LL, 4};
    rewrite(doc);
    expectReadError(tmp.path() / "s", "capture.json",
                    "\"roi\" [0, 0, 4294967300, 4] is not inside");
    doc["frames"][2]["roi"] = {0, 0, 18446744073709551615ULL, 4};
    rewrite(doc);
    expectReadError(tmp.path() / "s", "capture.json", "\"roi\" must be [x, y, width, height]");
    // A NUL inside a file name would open a shorter name.
    doc = original;
    doc["frames"][0]["file"] = std::string("left-off.png\0x", 14);
    rewrite(doc);
    expectReadError(tmp.path() / "s", "capture.json", "no control characters");
    // An LED listed twice in one frame.
    doc = original;
    doc["frames"][2]["lit"] = {"middle", "middle"};
    rewrite(doc);
    expectReadError(tmp.path() / "s", "capture.json", "listed twice in \"lit\"");
}
