#include "rosa/capture/capture_set.h"
#include "rosa/core/atomic_file.h"
#include "rosa/testing/paths.h"

#include <gtest/gtest.h>

#include <fstream>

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
    // The manifest is the format, field for field.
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
