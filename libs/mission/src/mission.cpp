#include "rosa/mission/mission.h"

#include <spdlog/spdlog.h>

#include <unistd.h>

#include <cmath>
#include <random>
#include <sstream>

#include "rosa/hub/client.h"
#include "rosa/mission/sim_world.h"
#include "rosa/scene/renderer.h"
#include "rosa/tracking/fix.h"

namespace rosa::mission {

using namespace std::chrono_literals;
using nlohmann::json;

int MissionResult::localized() const {
    int n = 0;
    for (const auto& s : stops)
        n += s.estimatedBaseMm ? 1 : 0;
    return n;
}

double MissionResult::worstErrorPercent() const {
    double worst = 0;
    for (const auto& s : stops)
        if (s.estimatedBaseMm && s.rangeMm > 0)
            worst = std::max(worst, 100.0 * s.errorMm / s.rangeMm);
    return worst;
}

double physicalFloorSeconds(const tracking::StopRecord& record, double fps, int exposures) {
    // Each state (background, each LED, each follow step's two) needs `exposures` frames.
    const int states = 4 + 2 * record.followSteps;
    const double frames = states * exposures / fps;
    // The marker board's commands and replies, 10 bits a byte at 2400 baud.
    const double switching = record.timings.ledLineBytes * 10 / 2400.0;
    return frames + switching + record.timings.ptuTravelS;
}

namespace {

std::string secretForThisRun(unsigned seed) {
    std::mt19937_64 rng(seed * 7919ULL + static_cast<unsigned>(::getpid()));
    std::string s;
    for (int i = 0; i < 32; ++i)
        s.push_back("0123456789abcdef"[rng() % 16]);
    return s;
}

}  // namespace

MissionResult runMission(const MissionOptions& options, const Progress& progress) {
    const auto say = [&](const std::string& line) {
        if (progress)
            progress(line);
    };
    Clock& clock = SteadyClock::instance();
    SimWorldOptions worldOptions;
    worldOptions.calibration = options.calibration;
    worldOptions.secret = secretForThisRun(options.seed);
    worldOptions.roverStart = {options.route.startXMm, options.route.startYMm,
                               options.route.startHeadingDeg};
    worldOptions.cameras.framesPerSecond = options.cameraFps;
    worldOptions.seed = options.seed;
    say("starting the simulated world (hub, rosad, PTU, cameras)");
    SimWorld world(worldOptions, clock);

    hub::ClientOptions clientOptions;
    clientOptions.hub = world.hubEndpoint();
    clientOptions.secret = world.secret();
    clientOptions.moduleName = "lander-tracker";
    hub::Client hub(clientOptions);
    hub.connect();

    auto ptu = ptu::Driver::openPort(world.ptuDevice());
    tracking::HubMarkerLink marker(hub);
    tracking::MobilityLink rover(hub, "rosad", clock);
    rover.start();
    tracking::Tracker tracker(options.calibration, world.leftCamera(), world.rightCamera(), *ptu,
                              marker, clock, options.tracker);

    MissionResult result;
    result.route = options.route.name;
    const TimePoint missionStart = clock.now();
    const double ledHeight = worldOptions.ledHeightMm;
    // The operator points the PTU at the rover's first stop before tracking starts.
    bool aimed = false;
    int index = 0;
    for (const Stop& stop : options.route.stops) {
        ++index;
        StopReport report;
        report.index = index;
        report.label = stop.label;
        report.plannedXMm = stop.xMm;
        report.plannedYMm = stop.yMm;
        std::ostringstream head;
        head << "stop " << index << "/" << options.route.stops.size() << " (" << stop.label
             << ") at (" << std::lround(stop.xMm) << ", " << std::lround(stop.yMm) << ") mm";
        say(head.str() + ": driving");
        try {
            json drive{{"mode", "face"},
                       {"x_mm", stop.xMm},
                       {"y_mm", stop.yMm},
                       {"speed_mm_s", options.cruiseMmS}};
            report.drive = rover.drive(drive, 600s);
        } catch (const std::exception& e) {
            report.drive = std::string("drive failed: ") + e.what();
            spdlog::warn("mission: {}", report.drive);
        }
        const Eigen::Vector3d planned(stop.xMm, stop.yMm, ledHeight);
        if (!aimed) {
            const frames::PtuAngles a = scene::aimAt(options.calibration, planned);
            ptu->moveTo(a.panDeg, std::clamp(a.tiltDeg, -45.0, 30.0));
            ptu->awaitMotion();
            aimed = true;
        }
        stereo::Predictions predicted{{rosa::Led::Middle, planned}};
        say(head.str() + ": tracking");
        report.record = tracker.trackStop(&predicted);
        if (!report.record.ok && report.record.error.find("not found") != std::string::npos) {
            // Lost from view: point at where the rover was sent, and track again.
            say(head.str() + ": not in view; pointing at the planned stop");
            const frames::PtuAngles a = scene::aimAt(options.calibration, planned);
            ptu->moveTo(std::clamp(a.panDeg, ptu->panRange().min, ptu->panRange().max),
                        std::clamp(a.tiltDeg, ptu->tiltRange().min, ptu->tiltRange().max));
            ptu->awaitMotion();
            report.record = tracker.trackStop(&predicted);
        }
        report.trueBaseMm = world.trueLedBase(rosa::Led::Middle);
        report.rangeMm = report.trueBaseMm.head<2>().norm();
        if (const auto truth = world.trueRoverPose())
            report.trueHeadingDeg = truth->headingDeg;
        if (report.record.ok) {
            report.estimatedBaseMm = report.record.localization.roverBaseMm;
            report.errorMm = (*report.estimatedBaseMm - report.trueBaseMm).norm();
            if (report.record.localization.attitude)
                report.estimatedHeadingDeg = report.record.localization.attitude->headingDeg;
            const double timeMs =
                std::chrono::duration<double, std::milli>(clock.now().time_since_epoch()).count();
            std::optional<double> ageMs;
            if (auto it = report.record.litAt.find(rosa::Led::Middle);
                it != report.record.litAt.end())
                ageMs = std::clamp(toSeconds(clock.now() - it->second) * 1000, 0.0, 10000.0);
            if (!tracking::publishFix(hub, report.record.localization, timeMs, ageMs))
                spdlog::warn("mission: the hub did not take the fix");
        }
        report.floorS =
            physicalFloorSeconds(report.record, options.cameraFps, options.tracker.exposures);
        std::ostringstream line;
        line.setf(std::ios::fixed);
        line.precision(1);
        if (report.record.ok) {
            line << head.str() << ": error " << report.errorMm << " mm at " << report.rangeMm / 1000
                 << " m (" << 100 * report.errorMm / report.rangeMm << " %), pan "
                 << report.record.after.panDeg << ", tilt " << report.record.after.tiltDeg;
        } else {
            line << head.str() << ": FAILED: " << report.record.error;
        }
        say(line.str());
        result.stops.push_back(std::move(report));
    }
    result.wallS = toSeconds(clock.now() - missionStart);
    try {
        marker.allOff();
        rover.stop();
    } catch (const std::exception&) {
    }
    return result;
}

}  // namespace rosa::mission
