#include "rosa/mission/mission.h"

#include <spdlog/spdlog.h>

#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "rosa/hub/client.h"
#include "rosa/marker_client/hub_link.h"
#include "rosa/mission/route_runner.h"
#include "rosa/mission/sim_world.h"

namespace rosa::mission {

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

std::string randomSecret(std::size_t bytes) {
    std::string raw(bytes, '\0');
    std::size_t got = 0;
    while (got < bytes) {
        const ssize_t n = ::getrandom(raw.data() + got, bytes - got, 0);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw std::runtime_error(std::string("no secret: the system's random source failed: ") +
                                     std::strerror(errno));
        }
        got += static_cast<std::size_t>(n);
    }
    std::string hex;
    for (const char c : raw) {
        hex.push_back("0123456789abcdef"[(static_cast<unsigned char>(c) >> 4) & 0xf]);
        hex.push_back("0123456789abcdef"[static_cast<unsigned char>(c) & 0xf]);
    }
    return hex;
}

MissionResult runMission(const MissionOptions& options, const Progress& progress,
                         const StopSink& stopSink) {
    const auto say = [&](const std::string& line) {
        if (progress)
            progress(line);
    };
    Clock& clock = SteadyClock::instance();
    SimWorldOptions worldOptions;
    worldOptions.calibration = options.calibration;
    worldOptions.secret = randomSecret();
    worldOptions.roverStart = {options.route.startXMm, options.route.startYMm,
                               options.route.startHeadingDeg};
    worldOptions.cameras.framesPerSecond = options.cameraFps;
    worldOptions.seed = options.seed;
    worldOptions.field = options.field;
    say("starting the simulated world (hub, rosad, PTU, cameras)");
    SimWorld world(worldOptions, clock);

    hub::ClientOptions clientOptions;
    clientOptions.hub = world.hubEndpoint();
    clientOptions.secret = world.secret();
    clientOptions.moduleName = "lander-tracker";
    hub::Client hub(clientOptions);
    hub.connect();

    auto ptu = ptu::Driver::openPort(world.ptuDevice());
    marker_client::HubMarkerLink marker(hub);
    mobility_client::MobilityLink rover(hub, "rosad", clock);
    tracking::Tracker tracker(options.calibration, world.leftCamera(), world.rightCamera(), *ptu,
                              marker, clock, options.tracker);

    MissionResult result;
    result.route = options.route.name;
    const TimePoint missionStart = clock.now();
    RouteRunnerSettings settings;
    settings.cruiseMmS = options.cruiseMmS;
    settings.ledHeightMm = worldOptions.ledHeightMm;
    RouteHooks hooks;
    hooks.progress = [&](const RouteProgress& p) {
        if (p.step == RouteStep::DriveFailed)
            spdlog::warn("mission: {}", p.text());
        say(p.text());
    };
    // Each stop against the world's truth, read while the rover still stands there.
    hooks.stopDone = [&](const StopOutcome& outcome) {
        StopReport report;
        report.index = outcome.index;
        report.label = outcome.stop.label;
        report.plannedXMm = outcome.stop.xMm;
        report.plannedYMm = outcome.stop.yMm;
        report.drive = outcome.drive;
        report.record = outcome.record;
        report.trueBaseMm = world.trueLedBase(rosa::Led::Middle);
        report.rangeMm = report.trueBaseMm.head<2>().norm();
        if (const auto truth = world.trueRoverPose())
            report.trueHeadingDeg = truth->headingDeg;
        if (report.record.ok) {
            report.estimatedBaseMm = report.record.localization.roverBaseMm;
            report.errorMm = (*report.estimatedBaseMm - report.trueBaseMm).norm();
            if (report.record.localization.attitude)
                report.estimatedHeadingDeg = report.record.localization.attitude->headingDeg;
        }
        report.floorS =
            physicalFloorSeconds(report.record, options.cameraFps, options.tracker.exposures);
        RouteProgress where;
        where.index = outcome.index;
        where.count = static_cast<int>(options.route.stops.size());
        where.stop = outcome.stop;
        std::ostringstream line;
        line.setf(std::ios::fixed);
        line.precision(1);
        if (report.record.ok) {
            line << where.head() << ": error " << report.errorMm << " mm at "
                 << report.rangeMm / 1000 << " m (" << 100 * report.errorMm / report.rangeMm
                 << " %), pan " << report.record.after.panDeg << ", tilt "
                 << report.record.after.tiltDeg;
        } else {
            line << where.head() << ": FAILED: " << report.record.error;
        }
        say(line.str());
        if (stopSink)
            stopSink(report);
        result.stops.push_back(std::move(report));
    };
    RouteRunner runner(options.calibration, tracker, *ptu, &rover, &hub, clock, settings,
                       std::move(hooks));
    runner.run(options.route);
    result.wallS = toSeconds(clock.now() - missionStart);
    if (runner.foreignStop()) {
        result.failure = *runner.foreignStop();
        say("FAILED: " + result.failure);
    }
    try {
        marker.allOff();
    } catch (const std::exception&) {
    }
    return result;
}

}  // namespace rosa::mission
