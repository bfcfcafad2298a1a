// The tracking loop against one simulated world (hub, rosad --sim, the PTU simulator on a
// pty, the two cameras), through the real PTU driver and the marker board through the hub.
#include "rosa/tracking/tracker.h"

#include <gtest/gtest.h>

#include "rosa/mission/mission.h"
#include "world_rig.h"

using namespace rosa;
using namespace std::chrono_literals;

namespace {

constexpr const char* kSecret = "tracker-test-secret-0123456789";

// The world with a rover standing at `pose`, and the tracker's end of the links.
struct Rig : rosa::testing::WorldRig {
    explicit Rig(rosad::SitePose pose, camera::SimulatedCameraOptions cameras = {})
        : WorldRig(pose, kSecret, "lander-tracker", cameras) {}
    void aim(double panOffsetDeg, double tiltOffsetDeg) {
        const frames::PtuAngles a =
            scene::aimAt(world->calibration(), world->trueLedBase(Led::Middle));
        ptu->moveTo(a.panDeg + panOffsetDeg, a.tiltDeg + tiltOffsetDeg);
        ptu->awaitMotion();
    }
    tracking::Tracker tracker(tracking::TrackerSettings s = {}) {
        return tracking::Tracker(world->calibration(), world->leftCamera(), world->rightCamera(),
                                 *ptu, *marker, SteadyClock::instance(), s);
    }
};

bool insideZone(const cv::Point2d& p) {
    return std::abs(p.x - 320) <= 50 && std::abs(p.y - 240) <= 40;
}

}  // namespace

TEST(Tracker, FollowsUntilTheMiddleLedIsInsideTheZoneInBothImages) {
    Rig rig({-5000, 400, 170});
    rig.aim(9, -6);  // the operator's aim is off: the LED sits far from the centre
    tracking::Tracker tracker = rig.tracker();
    const tracking::StopRecord r = tracker.trackStop();
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_TRUE(r.middleBefore);
    EXPECT_FALSE(insideZone(*r.middleBefore));
    EXPECT_GE(r.followSteps, 1);
    ASSERT_TRUE(r.leftAfter && r.rightAfter);
    EXPECT_TRUE(insideZone(*r.leftAfter)) << *r.leftAfter;
    EXPECT_TRUE(insideZone(*r.rightAfter)) << *r.rightAfter;
    const double error = (r.localization.roverBaseMm - rig.world->trueLedBase(Led::Middle)).norm();
    EXPECT_LT(error, 0.005 * 5000) << "error " << error << " mm";
    EXPECT_TRUE(r.limit.empty());
    EXPECT_GT(r.timings.framesDropped, 0);  // stale frames after each switch were skipped
}

TEST(Tracker, ATargetBeyondThePanLimitIsReportedNotChased) {
    // Bearing 12 deg from the lander: centring it needs pan -168, past the -160 limit.
    const double b = 12 * M_PI / 180;
    Rig rig({5000 * std::cos(b), 5000 * std::sin(b), 0});
    const frames::PtuAngles a =
        scene::aimAt(rig.world->calibration(), rig.world->trueLedBase(Led::Middle));
    rig.ptu->moveTo(-155, a.tiltDeg);
    rig.ptu->awaitMotion();
    tracking::Tracker tracker = rig.tracker();
    const tracking::StopRecord r = tracker.trackStop();
    EXPECT_NE(r.limit.find("pan"), std::string::npos) << r.limit;
    EXPECT_GE(r.after.panDeg, -160.0 - 1e-6);
    EXPECT_LE(rig.world->ptuState().panPosition, 0);
    const double degPerPosition = ptu::geometryFor(ptu::Model::Ptu46_70).arcsecPerPosition / 3600.0;
    EXPECT_GE(rig.world->ptuState().panPosition * degPerPosition, -160.0 - degPerPosition);
    EXPECT_TRUE(r.ok) << r.error;  // still in view at the limit, so still localized
}

TEST(Tracker, SaturatedLedsCloseByAreLocalizedAndTurnedDown) {
    Rig rig({-1500, 0, 180});
    rig.aim(0, 0);
    tracking::Tracker tracker = rig.tracker();
    const stereo::Predictions predicted{{Led::Middle, rig.world->trueLedBase(Led::Middle)}};
    const tracking::StopRecord r = tracker.trackStop(&predicted);
    ASSERT_TRUE(r.ok) << r.error;
    const stereo::LedResult& middle = r.localization.leds.at(Led::Middle);
    EXPECT_TRUE(middle.saturated);
    EXPECT_EQ(r.brightness.at(Led::Middle), 255);
    const double error = (r.localization.roverBaseMm - rig.world->trueLedBase(Led::Middle)).norm();
    EXPECT_LT(error, 0.005 * 1500) << "error " << error << " mm";
    // Remembered for this range: the next stop here lights it at half.
    EXPECT_LT(tracker.brightnessFor(Led::Middle, 1500.0), 255);
}

TEST(Tracker, AnUnpluggedCameraEndsTheStopWithTheReason) {
    Rig rig({-3000, 0, 180});
    rig.aim(0, 0);
    rig.world->rightCamera().unplug();
    tracking::Tracker tracker = rig.tracker();
    const tracking::StopRecord r = tracker.trackStop();
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("gone"), std::string::npos) << r.error;
}

// A real webcam's timing (docs/tracking.md, "Frame timing"): stamps jittered by ~1 ms and
// dropped frames.
namespace {
camera::SimulatedCameraOptions webcamWith(double jitterMs, double dropProbability) {
    camera::SimulatedCameraOptions c;
    c.webcam.seed = 7;
    c.webcam.timestampJitterMs = jitterMs;
    c.webcam.dropProbability = dropProbability;
    return c;
}
}  // namespace

TEST(Tracker, StampsJitteredWithinTheMarginStillGiveAFix) {
    // Jitter sigma 1 ms, clipped at 3 sigma: inside the 3 ms margin (without it, a stamp
    // late by a fraction of a ms failed the stop). The margin carries it, not the retakes:
    // without the margin half the frames seem late, and nearly every pipelined pair (3 or
    // more a stop) would be retaken. A retake is still possible: a frame stamped early is
    // skipped (no margin on that side), so its pair may run into the next switch.
    Rig rig({-4000, 300, 170}, webcamWith(1.0, 0));
    rig.aim(6, -4);  // a follow step too: more switches, more frames near them
    tracking::TrackerSettings s;
    s.stampJitterMs = 1.0;
    tracking::Tracker tracker = rig.tracker(s);
    for (int stop = 0; stop < 2; ++stop) {
        const tracking::StopRecord r = tracker.trackStop();
        ASSERT_TRUE(r.ok) << "stop " << stop << ": " << r.error;
        EXPECT_LE(r.timings.retakes, 1);
        const double error =
            (r.localization.roverBaseMm - rig.world->trueLedBase(Led::Middle)).norm();
        EXPECT_LT(error, 0.005 * 4000) << "error " << error << " mm";
    }
}

TEST(Tracker, AFrameStampedPastTheMarginIsRefusedAndTheStopFailsWithoutRetakes) {
    // Stamps off by up to 30 ms (sigma 10) against a 1.5 ms margin (sigma 0.5): a frame that
    // seems to overlap the next switch by more than the margin is refused, not forgiven.
    Rig rig({-4000, 300, 170}, webcamWith(10.0, 0));
    rig.aim(6, -4);
    tracking::TrackerSettings s;
    s.stampJitterMs = 0.5;
    s.maxRetakes = 0;
    tracking::Tracker tracker = rig.tracker(s);
    const tracking::StopRecord r = tracker.trackStop();
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("ended after the next LED switch began"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("no retake left (0 per stop)"), std::string::npos) << r.error;
}

TEST(Tracker, ADroppedFrameIsRetakenAndTheStopLocalized) {
    // One frame in five never arrives; four exposures per state, so most pipelined pairs
    // lose one and their last frame runs into the next switch: refused, then retaken.
    Rig rig({-4000, 300, 170}, webcamWith(0, 0.2));
    rig.aim(0, 0);
    tracking::TrackerSettings s;
    s.exposures = 4;
    s.maxRetakes = 10;
    tracking::Tracker tracker = rig.tracker(s);
    const tracking::StopRecord r = tracker.trackStop();
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_GE(r.timings.retakes, 1);
    EXPECT_LE(r.timings.retakes, 10);
    const double error = (r.localization.roverBaseMm - rig.world->trueLedBase(Led::Middle)).norm();
    EXPECT_LT(error, 0.005 * 4000) << "error " << error << " mm";
}

TEST(Tracker, TheStampMarginIsThreeSigmaAtMostATenthOfTheFramePeriod) {
    Rig rig({-4000, 0, 170});  // 15 fps cameras: a period of 66.7 ms
    tracking::TrackerSettings s;
    EXPECT_EQ(rig.tracker(s).stampMargin(), fromSeconds(0.003));  // the default 1 ms sigma
    s.stampJitterMs = 0;
    EXPECT_EQ(rig.tracker(s).stampMargin(), Duration::zero());
    s.stampJitterMs = 10;  // 30 ms would forgive half an exposure: bounded at 6.7 ms
    EXPECT_EQ(rig.tracker(s).stampMargin(), fromSeconds(0.1 / 15));
}

TEST(Tracker, RefusesNonsenseTimingSettings) {
    tracking::TrackerSettings s;
    s.stampJitterMs = -1;
    EXPECT_THROW(s.validate(), std::invalid_argument);
    s.stampJitterMs = std::nan("");
    EXPECT_THROW(s.validate(), std::invalid_argument);
    s.stampJitterMs = 1;
    s.maxRetakes = 11;
    EXPECT_THROW(s.validate(), std::invalid_argument);
    s.maxRetakes = -1;
    EXPECT_THROW(s.validate(), std::invalid_argument);
}

TEST(Mission, ShortRouteEveryStopWithinHalfAPercentOfRange) {
    mission::MissionOptions o;
    o.route = mission::routeByName("short");
    o.calibration = rosa::testing::thesisCalibration();
    o.cruiseMmS = 150;
    const mission::MissionResult result = mission::runMission(o);
    ASSERT_EQ(result.stops.size(), 3u);
    for (const auto& s : result.stops) {
        ASSERT_TRUE(s.estimatedBaseMm) << "stop " << s.label << ": " << s.record.error;
        EXPECT_EQ(s.drive.find("failed"), std::string::npos) << s.drive;
        // The rover really went there (within its arrival tolerance and the unmodelled slip
        // that the fix of the stop before corrected).
        EXPECT_LT(std::hypot(s.trueBaseMm.x() - s.plannedXMm, s.trueBaseMm.y() - s.plannedYMm),
                  150.0)
            << "stop " << s.label;
        EXPECT_LT(s.errorMm, 0.005 * s.rangeMm) << "stop " << s.label;
        EXPECT_LT(s.record.timings.computeMs(), 500);  // generous: sanitizer builds run here
    }
    const nlohmann::json doc = mission::toJson(result, o);
    EXPECT_EQ(doc["route"], "short");
    EXPECT_TRUE(doc["stops"][0].contains("true_base_mm"));
    EXPECT_TRUE(doc["stops"][0].contains("estimated_base_mm"));
}
