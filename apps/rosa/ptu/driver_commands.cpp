// `rosa ptu --port PATH status|move|reset|halt|raw`: the PTU through the real driver.

#include <cmath>
#include <iostream>
#include <memory>

#include "ptu_commands.h"
#include "rosa/ptu/driver.h"

namespace rosa::cli {

namespace {

struct PtuOptions {
    std::string port;
    double timeoutSeconds = 1.5;
    double resetTimeoutSeconds = 60;
};

std::unique_ptr<ptu::Driver> openDriver(const PtuOptions& o) {
    if (o.port.empty())
        throw UsageError("--port PATH is required (a serial device or a simulator's link)");
    // Checked as the milliseconds used (1e-300 s would be 0 ms, NaN and 1e300 no number at
    // all); written so that NaN fails.
    if (!(o.timeoutSeconds >= 0.05 && o.timeoutSeconds <= 60))
        throw UsageError("--timeout must be 0.05 to 60 seconds");
    if (!(o.resetTimeoutSeconds >= 1 && o.resetTimeoutSeconds <= 600))
        throw UsageError("--reset-timeout must be 1 to 600 seconds");
    ptu::DriverOptions options;
    options.replyTimeout = std::chrono::milliseconds(std::lround(o.timeoutSeconds * 1000));
    options.resetTimeout = std::chrono::milliseconds(std::lround(o.resetTimeoutSeconds * 1000));
    return ptu::Driver::openPort(o.port, options);
}

nlohmann::json statusJson(ptu::Driver& d) {
    const auto pos = d.position();
    const auto info = d.info();
    const auto pan = d.panRange();
    const auto tilt = d.tiltRange();
    const double panDegPerPos = info.pan.degreesPerPosition();
    const double tiltDegPerPos = info.tilt.degreesPerPosition();
    return {{"port", d.description()},
            {"pan_deg", pos.panDeg},
            {"tilt_deg", pos.tiltDeg},
            {"pan_limits_deg", {pan.min, pan.max}},
            {"tilt_limits_deg", {tilt.min, tilt.max}},
            {"resolution_arcsec", {info.pan.arcsecPerPosition, info.tilt.arcsecPerPosition}},
            {"speed_deg_s", {info.pan.speed * panDegPerPos, info.tilt.speed * tiltDegPerPos}},
            {"acceleration_deg_s2",
             {info.pan.acceleration * panDegPerPos, info.tilt.acceleration * tiltDegPerPos}},
            {"speed_bounds_deg_s",
             {{info.pan.lowerSpeed * panDegPerPos, info.pan.upperSpeed * panDegPerPos},
              {info.tilt.lowerSpeed * tiltDegPerPos, info.tilt.upperSpeed * tiltDegPerPos}}},
            {"controller_limits_positions",
             {{info.pan.minPosition, info.pan.maxPosition},
              {info.tilt.minPosition, info.tilt.maxPosition}}},
            {"soft_limits", info.softLimitsEnabled},
            {"speed_mode", std::string(ptu::speedModeName(info.speedMode))},
            {"moving", d.isMoving()},
            {"firmware", info.firmware}};
}

void printStatus(const nlohmann::json& s) {
    std::printf("PTU on %s\n", s["port"].get<std::string>().c_str());
    std::printf("  position     pan %8.3f°   tilt %8.3f°%s\n", s["pan_deg"].get<double>(),
                s["tilt_deg"].get<double>(), s["moving"].get<bool>() ? "   (moving)" : "");
    std::printf("  limits       pan %.2f…%.2f°   tilt %.2f…%.2f°   (soft limits %s)\n",
                s["pan_limits_deg"][0].get<double>(), s["pan_limits_deg"][1].get<double>(),
                s["tilt_limits_deg"][0].get<double>(), s["tilt_limits_deg"][1].get<double>(),
                s["soft_limits"].get<bool>() ? "on" : "OFF");
    std::printf("  speed        pan %.2f°/s   tilt %.2f°/s\n", s["speed_deg_s"][0].get<double>(),
                s["speed_deg_s"][1].get<double>());
    std::printf("  acceleration pan %.2f°/s²   tilt %.2f°/s²\n",
                s["acceleration_deg_s2"][0].get<double>(),
                s["acceleration_deg_s2"][1].get<double>());
    std::printf("  resolution   pan %.4f″   tilt %.4f″ per position\n",
                s["resolution_arcsec"][0].get<double>(), s["resolution_arcsec"][1].get<double>());
    std::printf("  speed mode   %s\n", s["speed_mode"].get<std::string>().c_str());
    std::printf("  firmware     %s\n", s["firmware"].get<std::string>().c_str());
}

}  // namespace

void registerPtuDriverCommands(CLI::App& app) {
    auto o = std::make_shared<PtuOptions>();
    CLI::App* ptu =
        app.add_subcommand("ptu", "Drive a PTU-46 pan-tilt unit through the real driver");
    ptu->add_option("--port", o->port, "Serial device or simulator link, e.g. /dev/ttyUSB0")
        ->required();
    ptu->add_option("--timeout", o->timeoutSeconds, "Reply time-out for ordinary commands, seconds")
        ->capture_default_str();
    ptu->add_option("--reset-timeout", o->resetTimeoutSeconds,
                    "Time-out of the reset sequence, seconds")
        ->capture_default_str();
    ptu->require_subcommand(1);

    CLI::App* status = ptu->add_subcommand("status", "Position, limits, speeds and resolution");
    bool* statusJsonFlag = addJsonFlag(status);
    setAction(status, [o, statusJsonFlag] {
        auto d = openDriver(*o);
        const auto s = statusJson(*d);
        if (*statusJsonFlag) {
            printJson(s);
        } else {
            printStatus(s);
        }
        return 0;
    });

    struct MoveArgs {
        std::optional<double> pan, tilt;
        bool relative = false, wait = false;
    };
    auto m = std::make_shared<MoveArgs>();
    CLI::App* move =
        ptu->add_subcommand("move", "Move to angles in degrees (checked against the limits first)");
    move->add_option("--pan", m->pan, "Pan angle, degrees");
    move->add_option("--tilt", m->tilt, "Tilt angle, degrees (negative looks down)");
    move->add_flag("--relative", m->relative, "Angles are offsets from the current position");
    move->add_flag("--wait", m->wait, "Wait until the motion has ended");
    bool* moveJson = addJsonFlag(move);
    setAction(move, [o, m, moveJson] {
        if (!m->pan && !m->tilt)
            throw UsageError("give --pan and/or --tilt");
        auto d = openDriver(*o);
        const auto before = d->verifiedPosition();
        try {
            if (m->relative) {
                d->moveBy(m->pan, m->tilt);
            } else {
                d->moveTo(m->pan, m->tilt);
            }
        } catch (const ptu::LimitError& e) {
            const auto now = d->verifiedPosition();
            if (*moveJson) {
                printJson({{"refused", true},
                           {"reason", e.what()},
                           {"pan_deg", now.panDeg},
                           {"tilt_deg", now.tiltDeg}});
            }
            std::cerr << "rosa: move refused: " << e.what() << " (PTU stays at pan " << now.panDeg
                      << "°, tilt " << now.tiltDeg << "°)\n";
            return 1;
        }
        // With --wait the arrival is proven by reads that agree (a reply that lost a byte on
        // the line must not pass); without it the position is only a snapshot.
        const auto after = m->wait ? d->awaitArrival() : d->position();
        const auto target = m->wait ? after : d->target();  // arrived: the target, verified
        if (*moveJson) {
            printJson({{"refused", false},
                       {"waited", m->wait},
                       {"from", {{"pan_deg", before.panDeg}, {"tilt_deg", before.tiltDeg}}},
                       {"target", {{"pan_deg", target.panDeg}, {"tilt_deg", target.tiltDeg}}},
                       {"pan_deg", after.panDeg},
                       {"tilt_deg", after.tiltDeg}});
        } else {
            std::printf("target pan %.3f° tilt %.3f°; %s at pan %.3f° tilt %.3f°\n", target.panDeg,
                        target.tiltDeg, m->wait ? "arrived" : "now", after.panDeg, after.tiltDeg);
        }
        return 0;
    });

    CLI::App* reset =
        ptu->add_subcommand("reset", "Reset: calibrate both axes at their stops (tens of seconds)");
    bool* resetJson = addJsonFlag(reset);
    setAction(reset, [o, resetJson] {
        auto d = openDriver(*o);
        d->reset();
        const auto s = statusJson(*d);
        if (*resetJson) {
            printJson(s);
        } else {
            std::printf("reset done; limits measured again\n");
            printStatus(s);
        }
        return 0;
    });

    CLI::App* halt = ptu->add_subcommand("halt", "Stop both axes");
    bool* haltJson = addJsonFlag(halt);
    setAction(halt, [o, haltJson] {
        auto d = openDriver(*o);
        d->halt();
        const auto pos = d->position();
        if (*haltJson) {
            printJson({{"halted", true}, {"pan_deg", pos.panDeg}, {"tilt_deg", pos.tiltDeg}});
        } else {
            std::printf("halted at pan %.3f° tilt %.3f° (the axes decelerate to a stop)\n",
                        pos.panDeg, pos.tiltDeg);
        }
        return 0;
    });

    auto rawCommand = std::make_shared<std::string>();
    CLI::App* raw =
        ptu->add_subcommand("raw", "Send one controller command as typed, print the reply");
    raw->add_option("COMMAND", *rawCommand, "e.g. PP, TP-300, PS1500, V")->required();
    bool* rawJson = addJsonFlag(raw);
    setAction(raw, [o, rawCommand, rawJson] {
        auto d = openDriver(*o);
        const std::string reply = d->raw(*rawCommand);
        const bool ok = !reply.empty() && reply[0] == '*';
        if (*rawJson) {
            printJson({{"command", *rawCommand}, {"reply", reply}, {"ok", ok}});
        } else {
            std::printf("%s\n", reply.c_str());
        }
        if (!ok)
            std::cerr << "rosa: the PTU refused '" << *rawCommand << "': " << reply << "\n";
        return ok ? 0 : 1;
    });
}

}  // namespace rosa::cli
