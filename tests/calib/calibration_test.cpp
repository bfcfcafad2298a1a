#include "rosa/calib/calibration.h"
#include "rosa/core/atomic_file.h"
#include "rosa/core/bounded_file.h"
#include "rosa/testing/paths.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <Eigen/Dense>
#include <fstream>
#include <regex>

using namespace rosa::calib;

namespace {

std::string thesisFile() {
    return (rosa::testing::sourceDir() / "data/calib/thesis-lander.yaml").string();
}

std::string thesisText() {
    return rosa::readFile(thesisFile());
}

// Replaces the first match of `pattern` in the thesis file's text.
std::string edited(const std::string& pattern, const std::string& replacement) {
    return std::regex_replace(thesisText(), std::regex(pattern), replacement,
                              std::regex_constants::format_first_only);
}

void expectError(const std::string& text, const std::string& key, const std::string& words) {
    try {
        parseCalibration(text, "edited.yaml");
        ADD_FAILURE() << "no error for " << key;
    } catch (const CalibrationError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("edited.yaml"), std::string::npos) << what;
        EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
        EXPECT_NE(what.find(words), std::string::npos) << what;
    }
}

Eigen::Matrix3d printedR1() {
    Eigen::Matrix3d m;
    m << -0.0283, 0.9996, 0.0040, 0.2383, 0.0029, -0.9712, -0.9708, -0.0284, -0.2383;
    return m;
}

}  // namespace

TEST(Calibration, ThesisFileHoldsTable3And2) {
    const Calibration c = loadCalibration(thesisFile());
    EXPECT_EQ(c.left.imageSize, cv::Size(640, 480));
    EXPECT_DOUBLE_EQ(c.left.fx, 776.32);
    EXPECT_DOUBLE_EQ(c.left.oy, 266.70);
    EXPECT_DOUBLE_EQ(c.right.fy, 766.85);
    EXPECT_DOUBLE_EQ(c.right.distortion[1], -0.042);
    EXPECT_DOUBLE_EQ(c.stereo.T.x(), -398.55997);
    EXPECT_DOUBLE_EQ(c.lander.T3.z(), -1511.0);
    EXPECT_EQ(c.lander.panSign, 1.0);
    // The stored rotations are rotations, and within the printing precision (+-0.005 for
    // four decimals, plus R1's 0.4 % deviation) of the printed tables.
    EXPECT_LT(rotationDeviation(c.stereo.R), 1e-8);
    EXPECT_LT(rotationDeviation(c.lander.R1), 1e-8);
    EXPECT_LT((c.lander.R1 - printedR1()).cwiseAbs().maxCoeff(), 0.005);
}

TEST(Calibration, PrintedR1IsNotARotationAndIsProjected) {
    // Erratum 3: the printed R1 has singular values 1.004, 1.000, 0.996.
    const double deviation = rotationDeviation(printedR1());
    EXPECT_GT(deviation, 0.003);
    EXPECT_LT(deviation, kRotationTolerance);
    const Eigen::Matrix3d r = nearestRotation(printedR1());
    EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    // The file's R1 is that projection.
    EXPECT_LT((r - loadCalibration(thesisFile()).lander.R1).cwiseAbs().maxCoeff(), 1e-9);
    // The loader projects a printed matrix too.
    const std::string text = edited(R"(R1: \[[^\]]*\])",
                                    "R1: [ -0.0283, 0.9996, 0.0040, 0.2383, 0.0029, -0.9712, "
                                    "-0.9708, -0.0284, -0.2383 ]");
    EXPECT_LT((parseCalibration(text, "printed.yaml").lander.R1 - r).norm(), 1e-12);
}

TEST(Calibration, ErrorsNameTheKey) {
    expectError(edited(R"(\n   fx: 776.32)", ""), "left.fx", "missing");
    expectError(edited(R"(fx: 776.32)", "fx: -776.32"), "left.fx", "positive");
    expectError(edited(R"(fy: 766.85)", "fy: .nan"), "right.fy", "finite");
    expectError(edited(R"(fx: 776.32)", "fx: \"wide\""), "left.fx", "number");
    expectError(edited(R"(ox: 332.12)", "ox: 900"), "left.ox", "outside");
    expectError(edited(R"(distortion: \[ -0.020, -0.007, 0.003, 0.002, 0. \])",
                       "distortion: [ -0.020, -0.007 ]"),
                "left.distortion", "5 numbers");
    expectError(edited(R"(R: \[ 0.9995463953)", "R: [ 1.05"), "stereo.R", "not a rotation");
    expectError(edited(R"(T1: \[ -55.82, 168.73, 1169.67 \])", "T1: [ -55.82, 168.73 ]"),
                "lander.T1", "3 numbers");
    expectError(edited(R"(units: "mm")", "units: \"m\""), "units", "mm");
    expectError(edited(R"(format: "rosa-calibration/1")", "format: \"other\""), "format",
                "rosa-calibration/1");
    expectError(edited(R"(pan_sign: 1)", "pan_sign: 2"), "lander.pan_sign", "1 or -1");
    expectError(edited(R"(image_width: 640)", "image_width: 0"), "left.image_width", "positive");
}

TEST(Calibration, NotYamlIsAnError) {
    EXPECT_THROW(parseCalibration("{{{ not yaml", "bad.yaml"), CalibrationError);
    EXPECT_THROW(loadCalibration("/nonexistent/x.yaml"), CalibrationError);
}

TEST(Calibration, SaveLoadRoundTripAndNoOverwrite) {
    rosa::testing::TempDir dir;
    const Calibration c = loadCalibration(thesisFile());
    const auto file = dir.path() / "copy.yaml";
    saveCalibration(file, c);
    const Calibration back = loadCalibration(file);
    EXPECT_EQ(back.left.fx, c.left.fx);
    EXPECT_EQ(back.right.distortion, c.right.distortion);
    EXPECT_LT((back.lander.R1 - c.lander.R1).norm(), 1e-14);
    EXPECT_LT((back.stereo.T - c.stereo.T).norm(), 1e-12);
    EXPECT_THROW(saveCalibration(file, c), rosa::FileExistsError);
}

TEST(Calibration, UndistortInvertsTheLensModel) {
    const Calibration c = loadCalibration(thesisFile());
    for (const auto& cam : {c.left, c.right}) {
        for (const Eigen::Vector2d& n : {Eigen::Vector2d(0.4, 0.3), Eigen::Vector2d(-0.41, -0.3),
                                         Eigen::Vector2d(0.01, -0.02)}) {
            const Eigen::Vector2d px = cam.normalizedToPixel(n);
            EXPECT_LT((cam.undistortToNormalized(px) - n).norm(), 1e-9);
        }
    }
    // At the corner the lens (top left, where radial and tangential terms add)
    // moves the pixel by a few pixels: distortion is real.
    const Eigen::Vector3d corner(-0.42, -0.34, 1.0);
    EXPECT_GT((c.left.project(corner) - c.left.projectIdeal(corner)).norm(), 1.0);
}

// Issue 11: --calib at a FIFO or /dev/zero hung with memory growing; a YAML nested 50,000
// deep crashed the parser (SIGSEGV).
TEST(Calibration, RefusesFifosDevicesAndHugeFiles) {
    rosa::testing::TempDir dir;
    const auto fifo = dir.path() / "calib.yaml";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    try {
        loadCalibration(fifo);
        ADD_FAILURE() << "a FIFO loaded";
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find(fifo.string() + ": is a FIFO"), std::string::npos)
            << e.what();
    }
    try {
        loadCalibration("/dev/zero");
        ADD_FAILURE() << "/dev/zero loaded";
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find("character device"), std::string::npos) << e.what();
    }
    const auto big = dir.path() / "big.yaml";
    std::ofstream(big) << "%YAML:1.0\n---\n# " << std::string(rosa::kMaxCalibrationBytes, 'x');
    try {
        loadCalibration(big);
        ADD_FAILURE() << "a file over the limit loaded";
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find("more than the limit of 1048576 bytes"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Calibration, RefusesDeepNestingInsteadOfCrashing) {
    const std::string flow =
        "%YAML:1.0\n---\nformat: " + std::string(50000, '[') + "1" + std::string(50000, ']') + "\n";
    std::string dashes = "%YAML:1.0\n---\nformat:\n";
    for (int i = 0; i < 50000; ++i)
        dashes += "- ";
    dashes += "1\n";
    std::string blocks = "%YAML:1.0\n---\n";
    for (int i = 0; i < 40; ++i)
        blocks += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
    for (const std::string* text : {&flow, static_cast<const std::string*>(&dashes),
                                    static_cast<const std::string*>(&blocks)}) {
        try {
            parseCalibration(*text, "deep.yaml");
            ADD_FAILURE() << "a deep document parsed";
        } catch (const CalibrationError& e) {
            EXPECT_NE(std::string(e.what()).find("deep.yaml: nested"), std::string::npos)
                << e.what();
            EXPECT_NE(std::string(e.what()).find("more than the limit of 16"), std::string::npos)
                << e.what();
        }
    }
    // The real file nests 3 and loads.
    EXPECT_NO_THROW(loadCalibration(rosa::testing::sourceDir() / "data/calib/thesis-lander.yaml"));
}

// Issue 22: lander.T1 1e308 or [0, 0, 1e9] loaded, and `rosa localize` gave null or 896 km
// fixes. Every translation is range-checked as the rotations are: the chain's offsets and
// its total within the 15 m ROSA works in, the baseline within a 2 m bar.
TEST(Calibration, TranslationsAreRangeChecked) {
    const std::string t1 = R"(T1: \[ -55.82, 168.73, 1169.67 \])";
    expectError(edited(t1, "T1: [ 1e308, 0, 0 ]"), "lander.T1", "beyond 15000 mm");
    expectError(edited(t1, "T1: [ 0, 0, 1e9 ]"), "lander.T1", "beyond 15000 mm");
    expectError(edited(t1, "T1: [ 0, 0, 15001 ]"), "lander.T1", "beyond 15000 mm");
    expectError(edited(R"(T2: \[ 1080., 240., 372. \])", "T2: [ 0, -20000, 0 ]"), "lander.T2",
                "beyond");
    expectError(edited(R"(T3: \[ 0., 12.65, -1511. \])", "T3: [ 0, 0, -1.6e4 ]"), "lander.T3",
                "beyond");
    expectError(edited(R"(T: \[ -398.55997, -0.27456, 3.47171 \])", "T: [ -3000, 0, 0 ]"),
                "stereo.T", "beyond 2000 mm");
    // Each part within 15 m, the whole chain not: the camera 21 m from the base frame.
    const std::string both =
        std::regex_replace(edited(R"(T2: \[ 1080., 240., 372. \])", "T2: [ 10000, 0, 0 ]"),
                           std::regex(R"(T3: \[ 0., 12.65, -1511. \])"), "T3: [ 10000, 0, 0 ]");
    expectError(both, "lander.T1", "from the base frame");
    // 15 m itself is within.
    EXPECT_NO_THROW(parseCalibration(edited(t1, "T1: [ 0, 0, 14000 ]"), "edge.yaml"));
    // Writing is as strict as loading.
    rosa::testing::TempDir dir;
    Calibration c = loadCalibration(thesisFile());
    c.lander.T1 = Eigen::Vector3d(0, 0, 1e9);
    EXPECT_THROW(saveCalibration(dir.path() / "far.yaml", c), CalibrationError);
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "far.yaml"));
}

// OpenCV's parser narrows integers to 32 bits (image_width 2^32 + 640 read as 640) and
// reads a leading 0 as octal (0640 as 416): the integers are checked in the text, before.
TEST(Calibration, IntegersAreCheckedBeforeTheParserNarrowsThem) {
    const auto refused = [](const std::string& text, const std::string& words) {
        try {
            parseCalibration(text, "edited.yaml");
            ADD_FAILURE() << "no error for " << words;
        } catch (const CalibrationError& e) {
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
    };
    refused(edited(R"(image_width: 640)", "image_width: 4294967936"),
            "edited.yaml: line 10: '4294967936' is beyond a 32-bit integer");
    refused(edited(R"(image_width: 640)", "image_width: 0640"), "'0640' is not a decimal");
    refused(edited(R"(image_width: 640)", "image_width: 0x280"), "'0x280' is not a decimal");
    refused(edited(R"(fx: 776.32)", "fx: 4294967996"), "beyond a 32-bit integer");
    refused(edited(R"(pan_sign: 1)", "pan_sign: -4294967295"), "beyond a 32-bit integer");
    // Reals are not narrowed, and are range-checked after.
    expectError(edited(R"(image_width: 640)", "image_width: 4294967936.0"), "left.image_width",
                "above 8192");
    expectError(edited(R"(image_width: 640)", "image_width: 1e12"), "left.image_width",
                "above 8192");
    expectError(edited(R"(fx: 776.32)", "fx: 1e9"), "left.fx", "above 100 image widths");
    // Numbers in comments and strings are not values.
    EXPECT_NO_THROW(
        parseCalibration(thesisText() + "# 4294967936 0640\nnote: \"0640\"\n", "comment.yaml"));
}
