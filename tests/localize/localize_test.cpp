// The whole pipeline on the recorded capture sets (data/recordings) and through the `rosa`
// command line. Every bound is derived from the noise the set's manifest records:
//
//  centroid: for a least-squares Gaussian fit of a spot of flux F and width s in
//    background noise sigma_b per pixel, sigma_c^2 ~ 8 pi s^4 sigma_b^2 / F^2 (background
//    term) + s^2 / (F e) (the spot's own shot noise, e electrons per grey level).
//    sigma_b^2 = 2 (read^2 + ground / e): the difference of two frames.
//    s^2 = psf^2 + r^2 / 4 + 1/12 (disc of radius r, lens blur, pixel).
//    F = L b pi r^2 (radiance at full brightness, brightness, disc area).
//  depth: sigma_Z = Z^2 / (f B) * sqrt(2) sigma_c (the depth-error formula for the
//    disparity error of two independent centroids).
// Tests allow 5 sigma, plus a fixed allowance for 8-bit rounding where stated.
#include "rosa/calib/calibration.h"
#include "rosa/capture/capture_set.h"
#include "rosa/core/atomic_file.h"
#include "rosa/stereo/localizer.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

using namespace rosa;
using capture::Camera;
using rosa::Led;
namespace fs = std::filesystem;

namespace {

fs::path recordings() {
    return rosa::testing::sourceDir() / "data/recordings";
}

Eigen::Vector3d vec(const nlohmann::json& j) {
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// Exposures of each state the set holds (averaged by the localizer: noise / sqrt(n)).
double exposures(const nlohmann::json& truth) {
    return truth.contains("capture") ? truth["capture"]["exposures"].get<double>() : 1.0;
}

// Expected centroid noise (px) of one LED in one camera of a recorded set.
double centroidSigma(const nlohmann::json& truth, Led led, Camera camera) {
    const auto& r = truth["realism"];
    const double e = r["electrons_per_dn"], read = r["read_noise_dn"];
    const double ground = r["ground_mean_dn"].get<double>() *
                          (1 + r["ground_contrast"].get<double>());  // brightest ground
    const double radius =
        truth["leds"][rosa::ledName(led)][capture::toString(camera)]["diameter_px"].get<double>() /
        2;
    const double psf = r["psf_sigma_px"];
    const double s2 = psf * psf + radius * radius / 4 + 1.0 / 12;
    const double flux = r["led_full_radiance_dn"].get<double>() *
                        truth["brightness"].get<double>() * M_PI * radius * radius;
    const double sigmaB2 = 2 * (read * read + ground / e);
    return std::sqrt((8 * M_PI * s2 * s2 * sigmaB2 / (flux * flux) + s2 / (flux * e)) /
                     exposures(truth));
}

double depthSigma(const nlohmann::json& truth, Led led) {
    const double z = vec(truth["leds"][rosa::ledName(led)]["left"]["camera_mm"]).norm() / 1000;
    const double fb = rosa::testing::thesisCalibration().left.fx *
                      rosa::testing::thesisCalibration().stereo.T.norm() / 1000;  // px * m
    const double sc =
        std::max(centroidSigma(truth, led, Camera::Left), centroidSigma(truth, led, Camera::Right));
    return z * z / fb * std::sqrt(2.0) * sc * 1000;  // mm
}

std::vector<fs::path> recordedSets() {
    std::vector<fs::path> sets;
    for (const auto& entry : fs::directory_iterator(recordings())) {
        if (fs::exists(entry.path() / capture::kManifestName)) {
            sets.push_back(entry.path());
        }
    }
    std::sort(sets.begin(), sets.end());
    return sets;
}

struct Shell {
    int status;
    std::string out;
};

Shell run(const std::string& args) {
    const std::string command = std::string(ROSA_CLI_PATH) + " " + args + " 2>&1";
    Shell r{0, ""};
    FILE* pipe = popen(command.c_str(), "r");
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) {
        r.out.append(buf.data(), n);
    }
    const int status = pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace

TEST(LocalizeRecordings, EveryLedWithinTheNoiseBound) {
    const stereo::Localizer localizer(rosa::testing::thesisCalibration());
    const auto sets = recordedSets();
    ASSERT_EQ(sets.size(), 51u) << "data/recordings is incomplete";
    for (const auto& dir : sets) {
        SCOPED_TRACE(dir.filename().string());
        const capture::CaptureSet set = capture::readCaptureSet(dir);
        ASSERT_TRUE(set.manifest.truth);
        const auto& truth = *set.manifest.truth;
        const stereo::Localization result = localizer.localize(set);
        ASSERT_TRUE(result.positionOk) << result.leds.at(Led::Middle).error;
        for (const auto& [led, r] : result.leds) {
            ASSERT_TRUE(r.ok) << r.error;
            const auto& t = truth["leds"][rosa::ledName(led)];
            // 5 sigma of centroid noise + 0.03 px for 8-bit rounding and the ambient drift.
            const double left = 5 * centroidSigma(truth, led, Camera::Left) + 0.03;
            const double right = 5 * centroidSigma(truth, led, Camera::Right) + 0.03;
            EXPECT_NEAR(r.left.centroid.x, t["left"]["px"][0].get<double>(), left);
            EXPECT_NEAR(r.left.centroid.y, t["left"]["px"][1].get<double>(), left);
            EXPECT_NEAR(r.right.centroid.x, t["right"]["px"][0].get<double>(), right);
            EXPECT_NEAR(r.right.centroid.y, t["right"]["px"][1].get<double>(), right);
            // Position: 5 sigma of depth (lateral error is ~Z/f per px, far smaller) + 0.5 mm.
            EXPECT_LT((r.baseMm - vec(t["base_mm"])).norm(), 5 * depthSigma(truth, led) + 0.5)
                << rosa::ledName(led);
            // A true match reprojects within centroid noise.
            EXPECT_LT(r.residualPx, 5 * std::max(left, right));
        }
    }
}

TEST(LocalizeRecordings, HeadingWithinTheNoiseBound) {
    const stereo::Localizer localizer(rosa::testing::thesisCalibration());
    int checked = 0;
    for (const auto& dir : recordedSets()) {
        const std::string name = dir.filename().string();
        if (name.rfind("line-", 0) != 0 && name.rfind("side-", 0) != 0) {
            continue;
        }
        SCOPED_TRACE(name);
        const capture::CaptureSet set = capture::readCaptureSet(dir);
        const auto& truth = *set.manifest.truth;
        const stereo::Localization result = localizer.localize(set);
        ASSERT_TRUE(result.attitude) << result.attitudeError;
        ASSERT_EQ(result.attitudeFrom, "rear-front");
        // Two LEDs 250 mm apart, each off by up to sigma_Z in depth: the direction turns by
        // at most sqrt(2) sigma_Z / L radians (1 sigma), whatever the geometry.
        const double sigmaZ = std::max(depthSigma(truth, Led::Rear), depthSigma(truth, Led::Front));
        const double bound = 5 * std::sqrt(2.0) * sigmaZ / 250 * 180 / M_PI;
        double error = result.attitude->headingDeg - truth["rover"]["heading_deg"].get<double>();
        error = std::remainder(error, 360.0);
        EXPECT_LT(std::abs(error), bound);
        EXPECT_LT(std::abs(result.attitude->inclinationDeg), bound);
        ++checked;
    }
    EXPECT_EQ(checked, 30);  // 16 line points, 2 x 7 side-line points
}

// Table 7's statistics of five positions: sigma (eq. 6.3) of the distances to their mean,
// and the RMS of those distances.
std::pair<double, double> spread(const std::vector<Eigen::Vector3d>& points) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) {
        mean += p / static_cast<double>(points.size());
    }
    std::vector<double> d;
    double m = 0, sum = 0;
    for (const auto& p : points) {
        d.push_back((p - mean).norm());
        m += d.back() / static_cast<double>(points.size());
        sum += d.back() * d.back();
    }
    double var = 0;
    for (double x : d) {
        var += (x - m) * (x - m) / static_cast<double>(d.size());
    }
    return {std::sqrt(var), std::sqrt(sum / static_cast<double>(d.size()))};
}

TEST(LocalizeRecordings, RepeatabilityTable7) {
    const stereo::Localizer localizer(rosa::testing::thesisCalibration());
    for (const char* point : {"1.5", "2.0", "2.5"}) {
        SCOPED_TRACE(point);
        std::vector<Eigen::Vector3d> points;
        double sigmaZ = 0;
        for (int k = 1; k <= 5; ++k) {
            const auto set = capture::readCaptureSet(
                recordings() / (std::string("repeat-") + point + "m-" + std::to_string(k)));
            ASSERT_EQ(exposures(*set.manifest.truth), 8);
            sigmaZ = depthSigma(*set.manifest.truth, Led::Middle);
            const auto result = localizer.localize(set);
            ASSERT_TRUE(result.positionOk);
            EXPECT_EQ(result.leds.at(Led::Middle).exposures, 8);
            points.push_back(result.roverBaseMm);
        }
        const auto [sigma, rmsDistance] = spread(points);
        // RMS distance to the mean of 5 draws of sigma_Z noise (averaged exposures): under
        // 3 sigma_Z (chi, 4 dof).
        EXPECT_LT(rmsDistance, 3 * sigmaZ);
        // The target, in Table 7's definition.
        EXPECT_LE(sigma, 0.3);
    }
}

TEST(LocalizeRecordings, AppendixAPointLandsInOnePlace) {
    const stereo::Localizer localizer(rosa::testing::thesisCalibration());
    for (const char* point : {"1.7", "2.0", "2.3"}) {
        SCOPED_TRACE(point);
        const std::string name = std::string("appendix-a-") + point + "m-pan";
        const auto a = capture::readCaptureSet(recordings() / (name + "00"));
        const auto b = capture::readCaptureSet(recordings() / (name + "10"));
        ASSERT_EQ(a.manifest.panDeg, 0);
        ASSERT_EQ(b.manifest.panDeg, 10);
        const auto ra = localizer.localize(a), rb = localizer.localize(b);
        ASSERT_TRUE(ra.positionOk && rb.positionOk);
        const double bound = 5 * std::hypot(depthSigma(*a.manifest.truth, Led::Middle),
                                            depthSigma(*b.manifest.truth, Led::Middle)) +
                             0.5;
        EXPECT_LT((ra.roverBaseMm - rb.roverBaseMm).norm(), bound);
    }
}

TEST(LocalizeCli, RenderThenLocalizeRoundTrips) {
    rosa::testing::TempDir tmp;
    const std::string calib = rosa::testing::thesisCalibrationFile().string();
    const std::string dir = (tmp.path() / "set").string();
    const Shell render =
        run("render --calib " + calib + " --rover -3000,400,120 --aim --seed 9 --out " + dir);
    ASSERT_EQ(render.status, 0) << render.out;
    // Rendering into an existing set is refused.
    const Shell again =
        run("render --calib " + calib + " --rover -3000,400,120 --aim --seed 9 --out " + dir);
    EXPECT_EQ(again.status, 1);
    EXPECT_NE(again.out.find("refusing to overwrite"), std::string::npos) << again.out;

    const Shell localize = run("localize --calib " + calib + " --json " + dir);
    ASSERT_EQ(localize.status, 0) << localize.out;
    const auto doc = nlohmann::json::parse(localize.out);
    const auto truth = capture::readManifest(dir).truth.value();
    for (const char* led : {"rear", "middle", "front"}) {
        const auto& l = doc["leds"][led];
        ASSERT_TRUE(l.contains("left_px") && l.contains("right_px") && l.contains("camera_mm") &&
                    l.contains("base_mm") && l.contains("residual_px"))
            << l.dump();
        EXPECT_LT((vec(l["base_mm"]) - vec(truth["leds"][led]["base_mm"])).norm(),
                  5 * depthSigma(truth, rosa::parseLedName(led)) + 0.5);
    }
    EXPECT_EQ(doc["rover"]["base_mm"], doc["leds"]["middle"]["base_mm"]);
    EXPECT_NEAR(doc["rover"]["heading_deg"].get<double>(), 120, 2.0);
    EXPECT_TRUE(doc["rover"].contains("inclination_deg"));

    const Shell table = run("localize --calib " + calib + " " + dir);
    EXPECT_EQ(table.status, 0);
    EXPECT_NE(table.out.find("rover at"), std::string::npos) << table.out;
}

TEST(LocalizeCli, MiddleLedFailureExitsOne) {
    rosa::testing::TempDir tmp;
    const std::string calib = rosa::testing::thesisCalibrationFile().string();
    const std::string dir = (tmp.path() / "set").string();
    // The rover is behind the cameras' view: every LED is outside the image.
    ASSERT_EQ(
        run("render --calib " + calib +
            " --rover -3000,0,180 --pan 90 --tilt -20 --leds middle,front --seed 4 --out " + dir)
            .status,
        0);
    const Shell r = run("localize --calib " + calib + " --json " + dir);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("\"error\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("middle LED failed"), std::string::npos) << r.out;
    // A missing image is an error naming it.
    std::filesystem::remove(tmp.path() / "set" / "right-front.png");
    const Shell missing = run("localize --calib " + calib + " " + dir);
    EXPECT_EQ(missing.status, 1);
    EXPECT_NE(missing.out.find("right-front.png"), std::string::npos) << missing.out;
}

TEST(LocalizeCli, ExposuresAndCropsThroughTheCommandLine) {
    rosa::testing::TempDir tmp;
    const std::string calib = rosa::testing::thesisCalibrationFile().string();
    const std::string dir = (tmp.path() / "set").string();
    const Shell render = run("render --calib " + calib +
                             " --rover -2200,-200,160 --aim --leds middle,front --exposures 3 "
                             "--crop 12 --seed 21 --out " +
                             dir);
    ASSERT_EQ(render.status, 0) << render.out;
    const auto manifest = capture::readManifest(dir);
    EXPECT_EQ(manifest.frames.size(), 18u);  // 3 states x 2 cameras x 3 exposures
    EXPECT_TRUE(manifest.frames.front().roi.has_value());
    const auto all = nlohmann::json::parse(run("localize --calib " + calib + " --json " + dir).out);
    const auto first = nlohmann::json::parse(
        run("localize --calib " + calib + " --json --exposures 1 " + dir).out);
    EXPECT_EQ(all["leds"]["middle"]["exposures"], 3);
    EXPECT_EQ(first["leds"]["front"]["exposures"], 1);
    const auto truth = manifest.truth.value();
    EXPECT_LT((vec(all["rover"]["base_mm"]) - vec(truth["leds"]["middle"]["base_mm"])).norm(),
              5 * depthSigma(truth, Led::Middle) + 0.5);
    // Nonsense counts are usage errors (exit 2), naming the option.
    const Shell bad = run("render --calib " + calib +
                          " --rover -2200,0,180 --aim --exposures 0 "
                          "--out " +
                          (tmp.path() / "bad").string());
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.out.find("--exposures"), std::string::npos) << bad.out;
    EXPECT_FALSE(std::filesystem::exists(tmp.path() / "bad"));
}

// Issue 11: a PTU angle of 1e308 made `rosa localize` print null coordinates and exit 0;
// frames of another size than the calibration's were never noticed; a colour frame was
// converted silently.
TEST(LocalizeCli, BadAnglesSizesAndFramesAreNamed) {
    rosa::testing::TempDir tmp;
    const std::string calib = rosa::testing::thesisCalibrationFile().string();
    const std::string dir = (tmp.path() / "set").string();
    ASSERT_EQ(run("render --calib " + calib +
                  " --rover -3000,400,120 --aim --leds middle --seed 9 --out " + dir)
                  .status,
              0);
    const std::filesystem::path manifest = tmp.path() / "set" / capture::kManifestName;
    const std::string original = rosa::readFile(manifest);
    auto rewrite = [&](const std::string& text) {
        std::filesystem::remove(manifest);
        rosa::writeFileAtomically(manifest, text);
    };
    auto doc = nlohmann::json::parse(original);
    doc["ptu"]["pan_deg"] = 1e308;
    rewrite(doc.dump());
    const Shell huge = run("localize --calib " + calib + " --json " + dir);
    EXPECT_EQ(huge.status, 1) << huge.out;
    EXPECT_NE(huge.out.find("pan_deg"), std::string::npos) << huge.out;
    EXPECT_EQ(huge.out.find("null"), std::string::npos) << huge.out;

    // A calibration for 320x240 cameras against 640x480 frames.
    rewrite(original);
    std::string text = rosa::readFile(calib);
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"image_width: 640", "image_width: 320"},
          {"image_height: 480", "image_height: 240"}}) {
        for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from))
            text.replace(at, from.size(), to);
    }
    text = std::regex_replace(text, std::regex("o([xy]): [0-9.]+"), "o$1: 100.0");
    const auto small = tmp.path() / "small.yaml";
    rosa::writeFileAtomically(small, text);
    const Shell sizes = run("localize --calib " + small.string() + " " + dir);
    EXPECT_EQ(sizes.status, 1) << sizes.out;
    EXPECT_NE(sizes.out.find("the frames are 640x480 but the calibration's left camera is 320x240"),
              std::string::npos)
        << sizes.out;

    // A colour frame: converted, with a note on stderr and in the JSON.
    const auto frame = tmp.path() / "set" / "left-off.png";
    cv::Mat grey = cv::imread(frame.string(), cv::IMREAD_GRAYSCALE);
    cv::Mat colour;
    cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
    std::filesystem::remove(frame);
    cv::imwrite(frame.string(), colour);
    const Shell noted = run("localize --calib " + calib + " --json " + dir);  // stderr too
    EXPECT_EQ(noted.status, 0) << noted.out;
    EXPECT_NE(noted.out.find("rosa: note: "), std::string::npos) << noted.out;
    const auto result = nlohmann::json::parse(noted.out.substr(noted.out.find("\n{") + 1));
    ASSERT_TRUE(result.contains("notes")) << noted.out;
    EXPECT_NE(result["notes"][0].get<std::string>().find("left-off.png: colour frame converted"),
              std::string::npos);
}

TEST(LocalizeCli, AHugeSetIsRefusedFromItsManifestBeforeAFrameIsDecoded) {
    // The set: 128 frames of 8192x8192 against a 640x480 calibration. The sizes the
    // manifest gives are checked against the calibration before any frame is read; the
    // frames here are PNG headers only, so decoding one would fail differently.
    rosa::testing::TempDir tmp;
    nlohmann::json frames = nlohmann::json::array();
    std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x20\0\0\0\x20\0\x08\0\0\0\0", 29);
    for (int i = 0; i < 128; ++i) {
        const std::string name = "f" + std::to_string(i) + ".png";
        frames.push_back({{"camera", i % 2 ? "right" : "left"},
                          {"lit", i < 2 ? nlohmann::json::array() : nlohmann::json{"middle"}},
                          {"file", name}});
        rosa::writeFileAtomically(tmp.path() / name, png);
    }
    rosa::writeFileAtomically(tmp.path() / capture::kManifestName,
                              nlohmann::json{{"format", capture::kFormat},
                                             {"image_size", {8192, 8192}},
                                             {"ptu", {{"pan_deg", 0}, {"tilt_deg", 0}}},
                                             {"frames", frames}}
                                  .dump());
    const Shell r = run("localize --calib " + rosa::testing::thesisCalibrationFile().string() +
                        " " + tmp.path().string());
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("the frames are 8192x8192 but the calibration's left camera is 640x480"),
              std::string::npos)
        << r.out;
}

TEST(LocalizeCli, RenderFlagsAreCheckedBeforeAnythingIsRendered) {
    // Values that pass "not negative" but are no usable value: refused as usage errors (2),
    // nothing written.
    rosa::testing::TempDir tmp;
    const std::string calib = rosa::testing::thesisCalibrationFile().string();
    const std::string out = (tmp.path() / "set").string();
    for (const char* flags :
         {"--rover nan,0,0", "--rover -3000,1e308,0", "--psf 1e308", "--noise nan",
          "--brightness 7", "--ambient inf", "--pan 1e308", "--led-height -5", "--peak 0"}) {
        const std::string rover =
            std::string(flags).rfind("--rover", 0) == 0 ? "" : " --rover -3000,0,45";
        const Shell r = run("render --calib " + calib + rover + " " + flags + " --out " + out);
        EXPECT_EQ(r.status, 2) << flags << ": " << r.out;
        EXPECT_FALSE(std::filesystem::exists(out)) << flags;
    }
}
