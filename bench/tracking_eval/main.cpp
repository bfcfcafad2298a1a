// Fixes while the rover drives (beyond the thesis, which stopped it for every fix): the
// simulated rover drives straight away from the lander at 50 and 100 mm/s while the tracker
// takes fix after fix (one follow step each), against the stop-and-fix baseline in the
// same run. The LEDs are lit one after another, so the rover moves between their frames:
// the figures show what that costs and what two compensations buy back:
//  - time-stamping: the fix is the middle LED at the middle of its own exposure, not "now";
//  - motion compensation: the rear and front LEDs are moved to the middle LED's time with
//    the velocity of the last two fixes, before the LED spacing and heading are computed.
// Prints a table; ground truth comes from the simulated world (docs/tracking.md).
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>

#include "rosa/core/message_types.h"
#include "rosa/marker_client/hub_link.h"
#include "rosa/mission/sim_world.h"
#include "rosa/mobility_client/mobility_client.h"
#include "rosa/mobility_protocol/messages.h"
#include "rosa/testing/thesis_calibration.h"
#include "rosa/tracking/fix.h"
#include "rosa/tracking/tracker.h"

using namespace rosa;
using namespace std::chrono_literals;

namespace {

constexpr const char* kSecret = "tracking-eval-secret-0123456789";

struct TruthSample {
    TimePoint t;
    Eigen::Vector3d rear, middle, front;
};

struct Figures {
    double speed = 0;
    int fixes = 0, attempts = 0;
    double seconds = 0;
    double naiveSum = 0, naiveMax = 0, stampedSum = 0, stampedMax = 0;
    double spacingRawSum = 0, spacingCompSum = 0;
    int spacingCount = 0;
    double headingRawSum = 0, headingCompSum = 0;
    // rosad's own pose 0.3 s after it took the fix, against the truth: the fix applied as
    // "now", and carried forward from its exposure by rosad's odometry (age_ms).
    double roverAsNowSum = 0, roverAgedSum = 0;
    int roverAsNow = 0, roverAged = 0;
};

double headingOf(const Eigen::Vector3d& rear, const Eigen::Vector3d& front) {
    return std::atan2(front.y() - rear.y(), front.x() - rear.x()) * 180 / M_PI;
}

double angleDiff(double a, double b) {
    double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
    return std::abs(d);
}

Figures run(double speedMmS, int fixesWanted, const calib::Calibration& calibration) {
    mission::SimWorldOptions o;
    o.calibration = calibration;
    o.secret = kSecret;
    o.roverStart = {-2500, 0, 180};
    mission::SimWorld world(o);
    hub::ClientOptions c;
    c.hub = world.hubEndpoint();
    c.secret = kSecret;
    c.moduleName = "eval-tracker";
    hub::Client hub(c);
    hub.connect();
    c.moduleName = "eval-driver";
    hub::Client driverHub(c);
    driverHub.connect();
    auto ptu = ptu::Driver::openPort(world.ptuDevice());
    marker_client::HubMarkerLink marker(hub);
    const frames::PtuAngles a = scene::aimAt(calibration, world.trueLedBase(Led::Middle));
    ptu->moveTo(a.panDeg, a.tiltDeg);
    ptu->awaitMotion();

    std::mutex truthMutex;
    std::deque<TruthSample> truth;
    std::atomic<bool> stop{false};
    std::thread sampler([&] {
        while (!stop) {
            TruthSample s{SteadyClock::instance().now(), world.trueLedBase(Led::Rear),
                          world.trueLedBase(Led::Middle), world.trueLedBase(Led::Front)};
            {
                std::lock_guard<std::mutex> lock(truthMutex);
                truth.push_back(s);
            }
            std::this_thread::sleep_for(5ms);  // sampling the simulator's truth
        }
    });
    const auto truthAt = [&](TimePoint t) {
        std::lock_guard<std::mutex> lock(truthMutex);
        for (const auto& s : truth)
            if (s.t >= t)
                return s;
        return truth.back();
    };

    std::thread keepAlive;
    mobility_client::MobilityLink driver(driverHub, "rosad");
    if (speedMmS > 0) {
        driver.start();
        nlohmann::json drive{{"command_id", 1000}, {"mode", "straight"}, {"speed_mm_s", speedMmS}};
        driverHub.send("rosad", msg::MobilityCommand, mobility::protocol::Drive,
                       hub::Message::bytes(drive.dump()));
        keepAlive = std::thread([&] {
            while (!stop) {
                driver.keepAlive();
                std::this_thread::sleep_for(150ms);  // the watchdog's keep-alive period
            }
        });
    }

    tracking::TrackerSettings settings;
    settings.oneStepPerStop = true;
    tracking::Tracker tracker(calibration, world.leftCamera(), world.rightCamera(), *ptu, marker,
                              SteadyClock::instance(), settings);
    Figures f;
    f.speed = speedMmS;
    std::optional<std::pair<TimePoint, Eigen::Vector3d>> last;
    const TimePoint start = SteadyClock::instance().now();
    for (int i = 0; i < fixesWanted; ++i) {
        ++f.attempts;
        const tracking::StopRecord r = tracker.trackStop();
        const TimePoint done = SteadyClock::instance().now();
        if (!r.ok)
            continue;
        ++f.fixes;
        const auto& leds = r.localization.leds;
        const Eigen::Vector3d middle = leds.at(Led::Middle).baseMm;
        const TimePoint tm = r.litAt.at(Led::Middle);
        const double naive = (middle - truthAt(done).middle).norm();
        const double stamped = (middle - truthAt(tm).middle).norm();
        f.naiveSum += naive;
        f.naiveMax = std::max(f.naiveMax, naive);
        f.stampedSum += stamped;
        f.stampedMax = std::max(f.stampedMax, stamped);
        if (leds.at(Led::Rear).ok && leds.at(Led::Front).ok) {
            Eigen::Vector3d rear = leds.at(Led::Rear).baseMm, front = leds.at(Led::Front).baseMm;
            const TruthSample at = truthAt(tm);
            const double trueSpacing = (at.front - at.rear).norm();
            const double trueHeading = headingOf(at.rear, at.front);
            f.spacingRawSum += std::abs((front - rear).norm() - trueSpacing);
            f.headingRawSum += angleDiff(headingOf(rear, front), trueHeading);
            Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // mm/s, from the last two fixes
            if (last) {
                const double dt = toSeconds(tm - last->first);
                if (dt > 0)
                    velocity = (middle - last->second) / dt;
            }
            rear += velocity * toSeconds(tm - r.litAt.at(Led::Rear));
            front += velocity * toSeconds(tm - r.litAt.at(Led::Front));
            f.spacingCompSum += std::abs((front - rear).norm() - trueSpacing);
            f.headingCompSum += angleDiff(headingOf(rear, front), trueHeading);
            ++f.spacingCount;
        }
        last = std::pair{tm, middle};
        if (speedMmS > 0) {
            const bool aged = f.fixes % 2 == 0;
            const double age = toSeconds(SteadyClock::instance().now() - tm) * 1000;
            tracking::publishFix(hub, r.localization, 0,
                                 aged ? std::optional<double>(age) : std::nullopt);
            std::this_thread::sleep_for(300ms);  // rosad takes it and drives on
            const auto status = driver.status(1s);
            const auto truePose = world.trueRoverPose();
            if (status && truePose) {
                const double e = std::hypot(status->value("x_mm", 0.0) - truePose->xMm,
                                            status->value("y_mm", 0.0) - truePose->yMm);
                (aged ? f.roverAgedSum : f.roverAsNowSum) += e;
                ++(aged ? f.roverAged : f.roverAsNow);
            }
        }
    }
    f.seconds = toSeconds(SteadyClock::instance().now() - start);
    stop = true;
    sampler.join();
    if (keepAlive.joinable())
        keepAlive.join();
    try {
        driver.stop();
    } catch (const std::exception&) {
    }
    return f;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Fixes while the rover drives, against stop-and-fix (docs/evaluation.md)"};
    int fixes = 8;
    app.add_option("--fixes", fixes, "Fixes per speed")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    const calib::Calibration calibration = rosa::testing::thesisCalibration();
    std::printf(
        "speed mm/s | fixes | rate Hz | middle error, untimed: mean / max mm | time-stamped: "
        "mean / max mm | rear-front spacing error raw / compensated mm | heading error raw / "
        "compensated deg | rosad pose after a fix, fix as now / carried forward mm\n");
    for (double speed : {0.0, 50.0, 100.0}) {
        const Figures f = run(speed, fixes, calibration);
        const double n = std::max(1, f.fixes), m = std::max(1, f.spacingCount);
        std::printf(
            "%10.0f | %2d/%-2d | %7.2f | %14.1f / %5.1f | %14.1f / %5.1f | %16.1f / %5.1f | "
            "%14.2f / %5.2f | %10.1f / %5.1f%s\n",
            f.speed, f.fixes, f.attempts, f.fixes / f.seconds, f.naiveSum / n, f.naiveMax,
            f.stampedSum / n, f.stampedMax, f.spacingRawSum / m, f.spacingCompSum / m,
            f.headingRawSum / m, f.headingCompSum / m, f.roverAsNowSum / std::max(1, f.roverAsNow),
            f.roverAgedSum / std::max(1, f.roverAged), speed == 0 ? "   (baseline: stopped)" : "");
    }
    return 0;
}
