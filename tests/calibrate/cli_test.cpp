// `rosa calibrate` as an operator runs it: rendered views on disk, the real program.
#include "real_photographs.h"

#include "rosa/calib/calibration.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;

fs::path buildDir() {
    try {
        return rosa::testing::binaryDir();
    } catch (const std::exception&) {
        return fs::read_symlink("/proc/self/exe").parent_path().parent_path().parent_path();
    }
}

struct Outcome {
    int status = -1;
    std::string out;
};

// `withErrors`: stderr too (after stdout's text, for the messages).
Outcome run(const std::string& args, bool withErrors = false) {
    Outcome r;
    const std::string command = (buildDir() / "apps/rosa/rosa").string() + " " + args +
                                (withErrors ? " 2>&1" : " 2>/dev/null");
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr) {
        return r;
    }
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) {
        r.out.append(buf, n);
    }
    const int status = pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

TEST(CalibrateCli, StereoThenPtuOnRenderedViews) {
    rosa::testing::TempDir dir;
    const std::string thesis = rosa::testing::thesisCalibrationFile().string();
    const std::string board = " --board 9x6 --square 25";
    const fs::path views = dir.path() / "stereo";
    ASSERT_EQ(
        run("calibrate render --kind stereo --calib " + thesis + board + " --out " + views.string())
            .status,
        0);

    const fs::path out = dir.path() / "stereo.yaml";
    const auto stereo =
        run("calibrate stereo --left '" + (views / "left-*.png").string() + "' --right '" +
            (views / "right-*.png").string() + "'" + board + " --calib " + thesis + " --out " +
            out.string() + " --camera-info " + (dir.path() / "ros").string() + " --json");
    ASSERT_EQ(stereo.status, 0) << stereo.out;
    const auto doc = nlohmann::json::parse(stereo.out);
    for (const char* key :
         {"left_rms_px", "right_rms_px", "stereo_rms_px", "epipolar_px", "baseline"}) {
        ASSERT_TRUE(doc.contains(key)) << key;
    }
    EXPECT_LT(doc["stereo_rms_px"].get<double>(), 0.5);
    const double baseline = rosa::testing::thesisCalibration().stereo.T.norm();
    EXPECT_NEAR(doc["baseline"].get<double>(), baseline, 0.005 * baseline);
    EXPECT_FALSE(doc["left"]["not_found"].empty());  // listed, not dropped
    EXPECT_EQ(doc["predicted_error"].size(), 7u);
    // The file is one the localizer reads, and its lander chain is the one given.
    const auto loaded = rosa::calib::loadCalibration(out);
    EXPECT_EQ(loaded.lander.T3, rosa::testing::thesisCalibration().lander.T3);
    EXPECT_TRUE(fs::exists(dir.path() / "ros-left.yaml"));
    EXPECT_TRUE(fs::exists(dir.path() / "ros-right.yaml"));
    // Never over an existing file.
    EXPECT_EQ(run("calibrate stereo --left '" + (views / "left-*.png").string() + "' --right '" +
                  (views / "right-*.png").string() + "'" + board + " --out " + out.string())
                  .status,
              1);

    // The world step on one of those images (any board view serves the arithmetic).
    const fs::path worldOut = dir.path() / "world.yaml";
    const auto world =
        run("calibrate world --image " + (views / "left-00.png").string() + board + " --calib " +
            out.string() + " --t2 1000,200,300 --out " + worldOut.string() + " --json");
    ASSERT_EQ(world.status, 0) << world.out;
    EXPECT_LT(nlohmann::json::parse(world.out)["rms_px"].get<double>(), 0.3);
    EXPECT_EQ(rosa::calib::loadCalibration(worldOut).lander.T2, Eigen::Vector3d(1000, 200, 300));

    const fs::path ptuViews = dir.path() / "ptu";
    ASSERT_EQ(run("calibrate render --kind ptu --offset=-150,20,115 --calib " + out.string() +
                  board + " --out " + ptuViews.string())
                  .status,
              0);
    std::string captures;
    for (const auto& e : fs::directory_iterator(ptuViews)) {
        captures += " " + e.path().string();
    }
    const fs::path ptuOut = dir.path() / "ptu.yaml";
    const auto ptu = run("calibrate ptu --captures" + captures + board + " --calib " +
                         out.string() + " --out " + ptuOut.string() + " --json");
    ASSERT_EQ(ptu.status, 0) << ptu.out;
    const auto p = nlohmann::json::parse(ptu.out);
    EXPECT_GT(p["agreement_before_max_mm"].get<double>(), 30.0);
    EXPECT_LT(p["agreement_after_max_mm"].get<double>(), 10.0);
    EXPECT_LT(p["rms_after_px"].get<double>(), 0.5);
    EXPECT_EQ(p["predicted_error"].size(), 7u);  // the stereo covariance carried over
    rosa::calib::loadCalibration(ptuOut);
}

TEST(CalibrateCli, BadInputIsAUsageErrorOrAFailureWithAReason) {
    rosa::testing::TempDir dir;
    EXPECT_EQ(run("calibrate mono --images '/nonexistent/*.png' --board 9x6 --square 25 --out " +
                  (dir.path() / "m.yaml").string())
                  .status,
              2);
    EXPECT_EQ(run("calibrate mono --images x --board nine --square 25 --out m.yaml").status, 2);
}

}  // namespace

TEST(CalibrateCli, CaptureTakesPtuViewsLiveFromTheSimulatedHead) {
    rosa::testing::TempDir dir;
    const std::string thesis = rosa::testing::thesisCalibrationFile().string();
    const fs::path out = dir.path() / "ptu";
    const auto r = run("calibrate capture --sim --calib " + thesis +
                       " --board 9x6 --square 40 --pans=-10,0,10 --tilts=-15,-15,5 --out " +
                       out.string() + " --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto status = nlohmann::json::parse(r.out);
    EXPECT_EQ(status["views"], 2);
    EXPECT_TRUE(fs::exists(out / "view-000" / "capture.json"));
    EXPECT_TRUE(fs::exists(out / "view-001" / "capture.json"));
    // No cameras named and no --sim: a usage error.
    EXPECT_EQ(run("calibrate capture --board 9x6 --square 40 --out " + (dir.path() / "x").string())
                  .status,
              2);
}

namespace {

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// The sample's pairs copied as left-NN.jpg / right-NN.jpg (the layout docs/calibration.md
// asks for), `rightNames` giving each right image's new NN.
void copySample(const rosa::testing::OpenCvSample& sample, const fs::path& dir,
                const std::vector<size_t>& rightNames) {
    fs::create_directories(dir);
    for (size_t i = 0; i < sample.left.size(); ++i) {
        char l[32], r[32];
        std::snprintf(l, sizeof l, "left-%02zu.jpg", i);
        std::snprintf(r, sizeof r, "right-%02zu.jpg", rightNames[i]);
        fs::copy_file(sample.left[i], dir / l);
        fs::copy_file(sample.right[i], dir / r);
    }
}

std::string stereoArgs(const fs::path& dir, const fs::path& out) {
    return "calibrate stereo --left '" + (dir / "left-*.jpg").string() + "' --right '" +
           (dir / "right-*.jpg").string() + "' --board 9x6 --square 25 --no-coverage-check --out " +
           out.string();
}

}  // namespace

// Issue 18 as filed: `rosa calibrate stereo` on OpenCV's own stereo sample, as a new user
// would run it. It gave 43 px and a fifth of the baseline, exit 0; now it meets the
// sample's own 0.63 px, and the file it writes loads.
TEST(CalibrateCli, StereoOnRealPhotographs) {
    const auto sample = rosa::testing::openCvSample();
    if (!sample) {
        GTEST_SKIP() << rosa::testing::openCvSampleMissing();
    }
    rosa::testing::TempDir dir;
    std::vector<size_t> same(sample->left.size());
    for (size_t i = 0; i < same.size(); ++i) {
        same[i] = i;
    }
    copySample(*sample, dir.path() / "cal", same);
    const fs::path out = dir.path() / "stereo.yaml";
    const auto r = run(stereoArgs(dir.path() / "cal", out) + " --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto doc = nlohmann::json::parse(r.out);
    EXPECT_LE(doc["stereo_rms_px"].get<double>(), 0.50);
    EXPECT_LE(doc["epipolar_px"].get<double>(), 0.50);
    EXPECT_EQ(doc["per_pair"].size(), doc["pairs"].get<size_t>());
    EXPECT_TRUE(doc.contains("far_off_pairs"));
    const auto loaded = rosa::calib::loadCalibration(out);
    EXPECT_NEAR(loaded.stereo.T.norm(), doc["baseline"].get<double>(), 1e-9);
}

// The quality gate through the command: the right images of other moments (every pair
// mismatched) give an implausible fit, refused with what is wrong, and no file.
TEST(CalibrateCli, AnImplausibleStereoResultIsNotWritten) {
    const auto sample = rosa::testing::openCvSample();
    if (!sample) {
        GTEST_SKIP() << rosa::testing::openCvSampleMissing();
    }
    rosa::testing::TempDir dir;
    std::vector<size_t> shifted(sample->left.size());
    for (size_t i = 0; i < shifted.size(); ++i) {
        shifted[i] = (i + 1) % shifted.size();  // right-NN is the moment after left-NN
    }
    copySample(*sample, dir.path() / "cal", shifted);
    const fs::path out = dir.path() / "stereo.yaml";
    const auto r = run(stereoArgs(dir.path() / "cal", out), true);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_TRUE(contains(r.out, "implausible")) << r.out;
    EXPECT_TRUE(contains(r.out, "stereo RMS")) << r.out;
    EXPECT_TRUE(contains(r.out, "what to do")) << r.out;
    EXPECT_FALSE(fs::exists(out));
}

// Bad input: a clear error naming the files.
TEST(CalibrateCli, BadStereoInputNamesTheFiles) {
    rosa::testing::TempDir dir;
    const fs::path blank = dir.path() / "blank";
    fs::create_directories(blank);
    cv::Mat noise(480, 640, CV_8U);
    for (int i = 0; i < 10; ++i) {
        cv::randu(noise, 0, 255);
        char name[32];
        std::snprintf(name, sizeof name, "left-%02d.png", i);
        cv::imwrite((blank / name).string(), noise);
        std::snprintf(name, sizeof name, "right-%02d.png", i);
        cv::imwrite((blank / name).string(), noise);
    }
    // Photographs without a board.
    const auto none = run("calibrate stereo --left '" + (blank / "left-*.png").string() +
                              "' --right '" + (blank / "right-*.png").string() +
                              "' --board 9x6 --square 25 --out " + (dir.path() / "x.yaml").string(),
                          true);
    EXPECT_EQ(none.status, 1);
    EXPECT_TRUE(contains(none.out, "no board found in any of the 10")) << none.out;
    EXPECT_TRUE(contains(none.out, "left-03.png")) << none.out;
    // Left and right sets of different sizes: the unpaired one named, before any detection.
    fs::remove(blank / "right-07.png");
    const auto uneven =
        run("calibrate stereo --left '" + (blank / "left-*.png").string() + "' --right '" +
                (blank / "right-*.png").string() + "' --board 9x6 --square 25 --out " +
                (dir.path() / "x.yaml").string(),
            true);
    EXPECT_EQ(uneven.status, 2);
    EXPECT_TRUE(contains(uneven.out, "left-07.png (left)")) << uneven.out;
    EXPECT_TRUE(contains(uneven.out, "10 image(s) and --right 9")) << uneven.out;
    // Images of different sizes: both files named.
    cv::imwrite((blank / "right-07.png").string(), cv::Mat(240, 320, CV_8U, cv::Scalar(9)));
    const auto sizes =
        run("calibrate stereo --left '" + (blank / "left-*.png").string() + "' --right '" +
                (blank / "right-*.png").string() + "' --board 9x6 --square 25 --out " +
                (dir.path() / "x.yaml").string(),
            true);
    EXPECT_EQ(sizes.status, 1);
    EXPECT_TRUE(contains(sizes.out, "right-07.png: 320x240 differs from the 640x480 of"))
        << sizes.out;
    EXPECT_TRUE(contains(sizes.out, "left-00.png")) << sizes.out;
    EXPECT_FALSE(fs::exists(dir.path() / "x.yaml"));
}
