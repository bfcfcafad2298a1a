// The mission's report as it is written (rosa::mission::ReportWriter): checked before the
// mission runs, written stop by stop, and "complete" only when all of it was written; and
// the secret of the mission's world.
#include "rosa/mission/mission.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "rosa/core/atomic_file.h"
#include "rosa/testing/paths.h"
#include "rosa/testing/thesis_calibration.h"

using namespace rosa;
namespace fs = std::filesystem;

namespace {

mission::MissionOptions options() {
    mission::MissionOptions o;
    o.route = mission::routeByName("short");
    return o;
}

// A stop as the mission records it, with a capture set of noisy 640x480 frames (each PNG
// about 300 KB: noise does not compress).
mission::StopReport stop(int index) {
    mission::StopReport s;
    s.index = index;
    s.label = std::to_string(index);
    s.trueBaseMm = {-1000.0 * index, 0, 250};
    s.rangeMm = 1000.0 * index;
    s.record.ok = false;
    s.record.error = "not localized (test)";
    capture::CaptureSet& set = s.record.captureSet;
    set.manifest.imageSize = {640, 480};
    std::mt19937 rng(static_cast<unsigned>(index));
    for (capture::Camera camera : {capture::Camera::Left, capture::Camera::Right}) {
        set.manifest.frames.push_back(
            {camera, {}, std::string(capture::toString(camera)) + "-off.png", std::nullopt});
        cv::Mat image(480, 640, CV_8U);
        for (int i = 0; i < image.rows * image.cols; ++i)
            image.data[i] = static_cast<uchar>(rng() & 0xff);
        set.images.push_back(image);
    }
    return s;
}

nlohmann::json readReport(const fs::path& dir) {
    return nlohmann::json::parse(rosa::readFile(dir / "report.json"));
}

struct Shell {
    int status = -1;
    std::string out;
};

Shell run(const std::string& args) {
    const std::string command = std::string(ROSA_CLI_PATH) + " " + args + " 2>&1";
    Shell r;
    FILE* pipe = popen(command.c_str(), "r");
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0)
        r.out.append(buf.data(), n);
    const int status = pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace

TEST(MissionReport, AFolderThatCannotBeWrittenFailsBeforeAnythingRuns) {
    // /sys refuses new folders even to root: a read-only place.
    try {
        mission::ReportWriter writer("/sys/rosa-mission-report-test", options());
        ADD_FAILURE() << "a report folder in /sys was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/sys/rosa-mission-report-test"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("nothing was run"), std::string::npos) << e.what();
    }
    // The command line: refused at once, before the simulated world starts (the old one ran
    // the whole mission, then lost every result).
    const Shell r = run("mission --sim --route short --calib " +
                        rosa::testing::thesisCalibrationFile().string() +
                        " --out /sys/rosa-mission-report-test");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("cannot create the report folder"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("starting the simulated world"), std::string::npos) << r.out;
    // A folder that holds something is never written over.
    rosa::testing::TempDir tmp;
    rosa::writeFileAtomically(tmp.path() / "notes.txt", "keep");
    EXPECT_THROW(mission::ReportWriter(tmp.path(), options()), std::runtime_error);
}

TEST(MissionReport, EachStopIsWrittenAsItIsDone) {
    rosa::testing::TempDir tmp;
    const fs::path dir = tmp.path() / "report";
    mission::ReportWriter writer(dir, options());
    EXPECT_FALSE(readReport(dir)["complete"].get<bool>());  // there from the start
    writer.addStop(stop(1));
    // Before the mission ends, stop 1 is on disk: its capture set and the report so far.
    EXPECT_EQ(capture::readCaptureSet(dir / "stops/stop-01").images.size(), 2u);
    nlohmann::json doc = readReport(dir);
    EXPECT_FALSE(doc["complete"].get<bool>());
    ASSERT_EQ(doc["stops"].size(), 1u);
    EXPECT_EQ(doc["capture_sets"], nlohmann::json({"stops/stop-01"}));
    writer.addStop(stop(2));
    mission::MissionResult result;
    result.route = "short";
    result.stops = {stop(1), stop(2)};
    EXPECT_TRUE(writer.finish(result));
    doc = readReport(dir);
    EXPECT_TRUE(doc["complete"].get<bool>());
    EXPECT_TRUE(doc["unwritten"].empty());
    EXPECT_EQ(doc["stops"].size(), 2u);
    EXPECT_TRUE(fs::exists(dir / "summary.html"));
    EXPECT_TRUE(fs::exists(dir / "stops.csv"));
}

TEST(MissionReport, AFullDiskLeavesTheReportMarkedIncompleteSayingWhat) {
    // In a child whose files may grow to 64 KiB (RLIMIT_FSIZE: what a full disk or a quota
    // does to a writer): report.json fits, the capture sets' 300 KB frames do not.
    rosa::testing::TempDir tmp;
    const fs::path dir = tmp.path() / "report";
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
        const rlimit limit{64 * 1024, 64 * 1024};
        setrlimit(RLIMIT_FSIZE, &limit);
        int code = 4;
        try {
            mission::ReportWriter writer(dir, options());
            writer.addStop(stop(1));
            mission::MissionResult result;
            result.route = "short";
            result.stops = {stop(1)};
            code = writer.finish(result) ? 0 : 3;
        } catch (...) {
            code = 5;
        }
        _exit(code);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3) << "finish() said complete with a capture set unwritten";
    const nlohmann::json doc = readReport(dir);
    EXPECT_FALSE(doc["complete"].get<bool>());
    ASSERT_EQ(doc["unwritten"].size(), 1u) << doc["unwritten"].dump();
    EXPECT_EQ(doc["unwritten"][0].get<std::string>().rfind("stops/stop-01: ", 0), 0u)
        << doc["unwritten"].dump();
    EXPECT_TRUE(doc["capture_sets"].empty());
    EXPECT_EQ(doc["stops"].size(), 1u);  // the rest of the report is there
}

TEST(MissionSecret, ComesFromTheSystemsRandomSource) {
    const std::string a = mission::randomSecret(), b = mission::randomSecret();
    EXPECT_EQ(a.size(), 64u);
    EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos) << a;
    EXPECT_NE(a, b);
    // Not the old one, computable from the seed and the pid.
    std::mt19937_64 rng(1 * 7919ULL + static_cast<unsigned>(::getpid()));
    std::string old;
    for (int i = 0; i < 32; ++i)
        old.push_back("0123456789abcdef"[rng() % 16]);
    EXPECT_EQ(a.find(old), std::string::npos);
}

TEST(MissionCli, FlagsAreCheckedBeforeAnythingStarts) {
    // Numbers that pass a naive check but are no usable value: usage errors (2), and no
    // report folder is made.
    rosa::testing::TempDir tmp;
    const std::string calib = rosa::testing::thesisCalibrationFile().string();
    const fs::path out = tmp.path() / "out";
    for (const char* flags : {"--speed nan", "--exposures 0", "--hfov nan", "--fps 1e308"}) {
        const Shell r = run(std::string("mission --sim --route short --calib ") + calib + " " +
                            flags + " --out " + out.string());
        EXPECT_EQ(r.status, 2) << flags << ": " << r.out;
        EXPECT_FALSE(fs::exists(out)) << flags;
    }
    for (const char* flags : {"--start-x nan", "--start-y 1e308", "--start-heading inf"}) {
        const Shell r = run(std::string("sim --secret-file /nonexistent ") + flags);
        EXPECT_EQ(r.status, 2) << flags << ": " << r.out;
    }
}
