// `rosa follow-step`, `rosa sim`, `rosa mission`: the tracking system from the shell
// (docs/tracking.md).
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "rosa/cli/command.h"
#include "rosa/core/log.h"
#include "rosa/mission/mission.h"
#include "rosa/mission/sim_world.h"
#include "rosa/tracking/follow.h"

#ifdef ROSA_WITH_PLOTS
#include "plots.h"
#endif

namespace rosa::cli {

namespace {

using nlohmann::json;

std::atomic<bool> stopRequested{false};
extern "C" void onStopSignal(int) {
    stopRequested = true;
}

cv::Size parseSize(const std::string& text, const char* what) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w <= 0 || h <= 0)
        throw UsageError(std::string(what) + ": \"" + text + "\" is not WIDTHxHEIGHT");
    return {w, h};
}

calib::Calibration loadCalib(const std::string& path) {
    try {
        return calib::loadCalibration(path);
    } catch (const std::exception& e) {
        throw std::runtime_error(e.what());
    }
}

void registerFollowStep(CLI::App& app) {
    auto* cmd =
        app.add_subcommand("follow-step",
                           "One PTU follow step for an LED at pixel X Y of the left image (thesis "
                           "eqs. 5.1-5.2, signs per docs/seed-errata.md)");
    auto x = std::make_shared<double>(0), y = std::make_shared<double>(0);
    auto hfov = std::make_shared<double>(45), vfov = std::make_shared<double>(35);
    auto image = std::make_shared<std::string>("640x480");
    auto zone = std::make_shared<std::string>("100x80");
    cmd->add_option("X", *x, "LED column, pixels")->required();
    cmd->add_option("Y", *y, "LED row, pixels")->required();
    cmd->add_option("--hfov", *hfov, "Horizontal field of view, degrees")->capture_default_str();
    cmd->add_option("--vfov", *vfov, "Vertical field of view, degrees")->capture_default_str();
    cmd->add_option("--image", *image, "Image size WxH")->capture_default_str();
    cmd->add_option("--safe-zone", *zone, "Safe zone WxH at the centre")->capture_default_str();
    bool* asJson = addJsonFlag(cmd);
    setAction(cmd, [=] {
        tracking::FollowSettings s;
        s.hfovDeg = *hfov;
        s.vfovDeg = *vfov;
        s.image = parseSize(*image, "--image");
        s.safeZone = parseSize(*zone, "--safe-zone");
        tracking::FollowStep step;
        try {
            step = tracking::followStep({*x, *y}, s);
        } catch (const std::invalid_argument& e) {
            throw UsageError(e.what());
        }
        if (*asJson) {
            printJson({{"pan_move_deg", step.panMoveDeg},
                       {"tilt_move_deg", step.tiltMoveDeg},
                       {"inside_safe_zone", step.inside()}});
        } else if (step.inside()) {
            std::cout << "inside the safe zone: no move\n";
        } else {
            std::cout << "pan " << step.panMoveDeg << " deg, tilt " << step.tiltMoveDeg << " deg\n";
        }
        return 0;
    });
}

void registerSim(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "sim",
        "One simulated world: the hub, rosad with simulated tracks and marker board, the PTU "
        "on a pseudo-terminal and the two lander cameras, until Ctrl-C. Point the apps at it "
        "with the addresses it prints:\n"
        "  PTU Control:     ptu_control --port PTU_LINK\n"
        "  rosa ptu:        rosa ptu --port PTU_LINK status\n"
        "  Marker Control:  marker_control --hub HOST:PORT --secret-file FILE\n"
        "  Ground Station:  ground_station --hub HOST:PORT --secret-file FILE\n"
        "  rosa rover:      rosa rover --hub HOST:PORT --secret-file FILE status\n"
        "(the lander cameras are served to in-process trackers: rosa mission)");
    auto calibPath = std::make_shared<std::string>("data/calib/thesis-lander.yaml");
    auto secretFile = std::make_shared<std::string>();
    auto port = std::make_shared<int>(5600);
    auto ptuLink = std::make_shared<std::string>("/tmp/rosa-sim-ptu");
    auto startX = std::make_shared<double>(-1500), startY = std::make_shared<double>(0);
    auto startHeading = std::make_shared<double>(180);
    cmd->add_option("--calib", *calibPath, "Calibration file")->capture_default_str();
    cmd->add_option("--secret-file", *secretFile, "The hub's secret file (mode 600)")->required();
    cmd->add_option("--port", *port, "Hub port on 127.0.0.1")->capture_default_str();
    cmd->add_option("--ptu-link", *ptuLink, "Symlink to the PTU's pty")->capture_default_str();
    cmd->add_option("--start-x", *startX, "Rover start, site frame mm")->capture_default_str();
    cmd->add_option("--start-y", *startY, "Rover start, site frame mm")->capture_default_str();
    cmd->add_option("--start-heading", *startHeading, "Rover start heading, degrees CCW from +X")
        ->capture_default_str();
    setAction(cmd, [=] {
        if (*port < 1 || *port > 65535)
            throw UsageError("--port must be 1..65535");
        // Written so that NaN fails: the start pose must be a place on the site.
        if (!(std::fabs(*startX) <= 15000) || !(std::fabs(*startY) <= 15000) ||
            std::hypot(*startX, *startY) > 15000)
            throw UsageError("--start-x/--start-y must be within the site, 15 m of the lander");
        if (!(std::fabs(*startHeading) <= 360))
            throw UsageError("--start-heading must be -360..360 degrees");
        initLogging("rosa sim", "info");
        mission::SimWorldOptions o;
        o.calibration = loadCalib(*calibPath);
        o.secret = hub::readSecretFile(*secretFile);
        o.hub = {"127.0.0.1", static_cast<std::uint16_t>(*port)};
        o.ptuLink = *ptuLink;
        o.roverStart = {*startX, *startY, *startHeading};
        mission::SimWorld world(o);
        std::signal(SIGINT, onStopSignal);
        std::signal(SIGTERM, onStopSignal);
        std::cout << "rosa sim: running\n"
                  << "  hub       " << world.hubEndpoint().toString() << " (secret " << *secretFile
                  << ")\n"
                  << "  PTU       " << world.ptuDevice() << "\n"
                  << "  rosad     simulated tracks and marker board, rover at (" << *startX << ", "
                  << *startY << ") mm heading " << *startHeading << " deg\n"
                  << "Ctrl-C stops it.\n"
                  << std::flush;
        while (!stopRequested)
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        std::cout << "rosa sim: stopped\n";
        return 0;
    });
}

void registerMission(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "mission",
        "Drive the simulated rover along a route, tracking and localizing it at every "
        "stop, and write a report (report.json, stops.csv, summary.html, plots, "
        "the capture sets)");
    auto route = std::make_shared<std::string>("line");
    auto out = std::make_shared<std::string>();
    auto calibPath = std::make_shared<std::string>("data/calib/thesis-lander.yaml");
    auto sim = std::make_shared<bool>(false);
    auto speed = std::make_shared<double>(100);
    auto exposures = std::make_shared<int>(1);
    auto oneStep = std::make_shared<bool>(false);
    auto fps = std::make_shared<double>(15);
    auto seed = std::make_shared<unsigned>(1);
    auto field = std::make_shared<bool>(false);
    auto fieldSeed = std::make_shared<std::uint64_t>(1);
    auto fieldWithout = std::make_shared<std::vector<std::string>>();
    auto hfov = std::make_shared<double>(45), vfov = std::make_shared<double>(35);
    cmd->add_flag("--sim", *sim, "Run on the simulated world (the only kind there is yet)");
    cmd->add_option("--route", *route, "line, route1, route2 or short")->capture_default_str();
    cmd->add_option("--out", *out, "Report folder (must not exist, or be empty)")->required();
    cmd->add_option("--calib", *calibPath, "Calibration file")->capture_default_str();
    cmd->add_option("--speed", *speed, "Cruise speed between stops, mm/s")->capture_default_str();
    cmd->add_option("--exposures", *exposures, "Exposures per LED state")->capture_default_str();
    cmd->add_option("--fps", *fps, "Camera frame rate (15 or 30)")->capture_default_str();
    cmd->add_option("--hfov", *hfov, "Follow-step horizontal FOV, deg")->capture_default_str();
    cmd->add_option("--vfov", *vfov, "Follow-step vertical FOV, deg")->capture_default_str();
    cmd->add_flag("--one-step", *oneStep, "One follow step per stop, as the thesis did");
    cmd->add_option("--seed", *seed, "Noise seed")->capture_default_str();
    cmd->add_flag("--field", *field,
                  "A field world: hardware off the calibration (docs/simulation.md)");
    auto* fieldSeedOption =
        cmd->add_option("--field-seed", *fieldSeed, "Seed of the field world's draw (--field)")
            ->capture_default_str();
    auto* fieldWithoutOption =
        cmd->add_option("--field-without", *fieldWithout,
                        "Field effects left out, comma-separated (--field; names: "
                        "docs/simulation.md)")
            ->delimiter(',');
    bool* asJson = addJsonFlag(cmd);
    setAction(cmd, [=] {
        if (!*sim)
            throw UsageError("only --sim missions exist yet (no rover here): add --sim");
        if (!(*speed >= 10 && *speed <= 300))
            throw UsageError("--speed must be 10..300 mm/s");
        if (*fps != 15 && *fps != 30)
            throw UsageError("--fps must be 15 or 30");
        namespace fs = std::filesystem;
        initLogging("rosa mission", "warn");
        mission::MissionOptions o;
        try {
            o.route = mission::routeByName(*route);
        } catch (const std::invalid_argument& e) {
            throw UsageError(e.what());
        }
        o.calibration = loadCalib(*calibPath);
        o.cruiseMmS = *speed;
        o.cameraFps = *fps;
        o.seed = *seed;
        if ((fieldSeedOption->count() > 0 || fieldWithoutOption->count() > 0) && !*field)
            throw UsageError("--field-seed and --field-without need --field");
        if (*field) {
            o.field = scene::FieldEffects{};
            o.field->seed = *fieldSeed;
            try {
                for (const std::string& name : *fieldWithout)
                    o.field->set(name, false);
            } catch (const std::invalid_argument& e) {
                throw UsageError(std::string("--field-without: ") + e.what());
            }
        }
        o.tracker.exposures = *exposures;
        o.tracker.oneStepPerStop = *oneStep;
        o.tracker.follow.hfovDeg = *hfov;
        o.tracker.follow.vfovDeg = *vfov;
        try {
            o.tracker.validate();
        } catch (const std::invalid_argument& e) {
            throw UsageError(e.what());
        }
        // The report folder is checked, created and written to before anything runs; the
        // report then grows stop by stop.
        mission::ReportWriter report(*out, o);
        const mission::MissionResult result = mission::runMission(
            o, [&](const std::string& line) { std::cerr << "mission: " << line << "\n"; },
            [&](const mission::StopReport& stop) { report.addStop(stop); });
        // Plots first: the summary page links the ones that exist.
#ifdef ROSA_WITH_PLOTS
        try {
            writeMissionPlots(*out, result);
        } catch (const std::exception& e) {
            report.noteUnwritten("plots", e.what());
        }
#endif
        const bool complete = report.finish(result);
        const json doc = mission::toJson(result, o);
        if (*asJson) {
            json summary = doc["summary"];
            summary["report_complete"] = complete;
            if (!result.failure.empty())
                summary["failure"] = result.failure;
            printJson(summary);
        } else {
            std::cout << "mission " << *route << ": " << result.localized() << " of "
                      << result.stops.size() << " stops localized, worst error "
                      << doc["summary"]["worst_error_percent_of_range"] << " % of range\n"
                      << "report: " << fs::absolute(*out).string() << "/summary.html\n";
        }
        if (!result.failure.empty())
            std::cerr << "rosa: mission FAILED: " << result.failure << "\n";
        for (const auto& u : report.unwritten())
            std::cerr << "rosa: not written: " << u << "\n";
        if (!complete)
            std::cerr << "rosa: the report in " << *out
                      << " is INCOMPLETE (report.json says \"complete\": false)\n";
        return complete && result.failure.empty() &&
                       result.localized() == static_cast<int>(result.stops.size())
                   ? 0
                   : 1;
    });
}

}  // namespace

void registerTrackingCommands(CLI::App& app) {
    registerFollowStep(app);
    registerSim(app);
    registerMission(app);
}

}  // namespace rosa::cli
