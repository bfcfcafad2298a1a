// `rosa calibrate` as an operator runs it: rendered views on disk, the real program.
#include "rosa/calib/calibration.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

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

Outcome run(const std::string& args) {
    Outcome r;
    const std::string command =
        (buildDir() / "apps/rosa/rosa").string() + " " + args + " 2>/dev/null";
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
