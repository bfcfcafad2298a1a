// `rosa rover`: the rover's mobility from the shell, through the hub, to the rover daemon's
// mobility module (docs/mobility.md). Each call connects afresh under its own module name.
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "rosa/cli/command.h"
#include "rosa/core/log.h"
#include "rosa/hub/client.h"
#include "rosa/hub/server.h"
#include "rosa/mobility_client/mobility_client.h"
#include "rosa/mobility_protocol/drive_command.h"

namespace rosa::cli {
namespace {

using nlohmann::json;

struct RoverOptions {
    std::string hub = "127.0.0.1:5600";
    std::string secretFile;
    std::string rover = "rosad";
    std::string name;
    double timeout_s = 3.0;
};

std::atomic<bool> interrupted{false};
extern "C" void onInterrupt(int) {
    interrupted = true;
}

// One call's hub connection under its own module name, and the mobility client on it.
class RoverSession {
  public:
    explicit RoverSession(const RoverOptions& o) : options_(o) {
        if (o.secretFile.empty())
            throw UsageError("--secret-file is required");
        // Log lines go to stderr, warnings up: stdout carries the answer (and --json).
        initLogging("rosa rover", "warn");
        hub::ClientOptions c;
        try {
            c.hub = parseEndpoint(o.hub);
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string("--hub: ") + e.what());
        }
        c.secret = hub::readSecretFile(o.secretFile);
        c.moduleName = o.name.empty() ? "rosa-rover-" + std::to_string(::getpid()) : o.name;
        c.autoReconnect = false;
        hub_ = std::make_unique<hub::Client>(c);
        hub_->connect();
        mobility_client::ClientOptions m;
        m.rover = o.rover;
        m.replyTimeout = fromSeconds(o.timeout_s);
        m.hubLostGrace = Duration::zero();  // no reconnect: a lost hub is final
        link_ = std::make_unique<mobility_client::MobilityLink>(*hub_, SteadyClock::instance(), m);
    }

    mobility_client::MobilityLink& link() { return *link_; }
    Duration timeout() const { return fromSeconds(options_.timeout_s); }

  private:
    RoverOptions options_;
    std::unique_ptr<hub::Client> hub_;
    std::unique_ptr<mobility_client::MobilityLink> link_;
};

int runDrive(const RoverOptions& options, const json& drive, bool wait) {
    // Validate locally first: a usage error is the shell user's, not the rover's.
    try {
        mobility::driveCommandFromJson(drive);
    } catch (const std::exception& e) {
        throw UsageError(e.what());
    }
    RoverSession session(options);
    auto& link = session.link();
    link.start();  // idempotent: the rover is started
    if (!wait) {
        link.driveAccepted(drive);
        std::cout << "accepted: " << drive.dump() << "\n";
        std::cerr << "note: the rover's watchdog stops it about a second after the command, "
                     "as only this program's keep-alives count for it: use --wait\n";
        return 0;
    }
    const auto id = link.driveAccepted(drive);
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    try {
        const auto reason =
            link.waitMotionEnd(id, std::chrono::hours(24), [] { return interrupted.load(); });
        std::cout << "done: " << reason << "\n";
        return 0;
    } catch (const mobility_client::LinkError& e) {
        std::cerr << "rosa: " << e.what() << "\n";
        return 1;
    }
}

void printStatus(const json& s) {
    auto num = [&](const char* key) {
        std::ostringstream o;
        o.setf(std::ios::fixed);
        o.precision(1);
        o << s.value(key, 0.0);
        return o.str();
    };
    std::cout << "state          " << s.value("state", "?")
              << (s["mode"].is_string() ? " (" + s["mode"].get<std::string>() + ")" : "") << "\n"
              << "X              " << num("x_mm") << " mm\n"
              << "Y              " << num("y_mm") << " mm\n"
              << "heading        " << num("heading_deg") << " deg\n"
              << "left speed     " << num("left_speed_mm_s") << " mm/s\n"
              << "right speed    " << num("right_speed_mm_s") << " mm/s\n"
              << "ROSA speed     " << num("speed_mm_s") << " mm/s (average "
              << num("average_speed_mm_s") << ")\n"
              << "position from  " << s.value("position_source", "?") << "\n"
              << "from lander    " << num("distance_from_lander_mm") << " mm of "
              << s["tether"].value("reach_mm", 0.0) << " mm\n";
    if (!s.value("last_stop_reason", std::string()).empty())
        std::cout << "last stop      " << s["last_stop_reason"].get<std::string>() << "\n";
    if (!s.value("fault", std::string()).empty())
        std::cout << "fault          " << s["fault"].get<std::string>() << "\n";
}

}  // namespace

void registerRoverCommands(CLI::App& app) {
    auto* rover =
        app.add_subcommand("rover", "Drive the rover through the hub (rosad's mobility module)");
    rover->fallthrough();
    auto options = std::make_shared<RoverOptions>();
    rover->add_option("--hub", options->hub, "The hub, HOST:PORT")->capture_default_str();
    rover->add_option("--secret-file", options->secretFile, "The deployment's hub secret file");
    rover->add_option("--rover", options->rover, "The rover daemon's hub module name")
        ->capture_default_str();
    rover->add_option("--name", options->name,
                      "This program's hub module name (default rosa-rover-PID)");
    rover->add_option("--timeout", options->timeout_s, "Seconds to wait for an answer")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    rover->require_subcommand(1);

    auto* status = rover->add_subcommand("status", "Print the rover's status (Figure 25)");
    bool* json_ = addJsonFlag(status);
    setAction(status, [=] {
        RoverSession session(*options);
        const auto s = session.link().status(session.timeout());
        if (!s)
            throw std::runtime_error("no status from the rover daemon '" + options->rover +
                                     "' within the time-out (is rosad running?)");
        if (*json_)
            printJson(*s);
        else
            printStatus(*s);
        return 0;
    });

    auto* stop = rover->add_subcommand("stop", "Stop the rover now");
    setAction(stop, [=] {
        RoverSession(*options).link().stopAccepted();
        std::cout << "stop accepted\n";
        return 0;
    });

    auto* start = rover->add_subcommand("start", "Activate the rover (drive commands do it too)");
    setAction(start, [=] {
        RoverSession(*options).link().start();
        std::cout << "rover started\n";
        return 0;
    });

    auto* relocalize = rover->add_subcommand(
        "relocalize",
        "Accept a re-localization: the next fix is taken however far it jumps from odometry");
    setAction(relocalize, [=] {
        RoverSession(*options).link().relocalize();
        std::cout << "relocalization armed: the next fix from a fix source is taken\n";
        return 0;
    });

    auto* drive = rover->add_subcommand("drive", "Drive in one of the seven modes");
    drive->require_subcommand(1);
    auto addWait = [](CLI::App* c, std::shared_ptr<bool> wait) {
        c->add_flag("--wait", *wait,
                    "Return when the motion ends; exit 1 if it was refused or stopped");
    };

    {
        auto* c = drive->add_subcommand("basic", "Mode 1: left and right track speeds");
        auto l = std::make_shared<double>(), r = std::make_shared<double>();
        auto wait = std::make_shared<bool>(false);
        c->add_option("--left", *l, "Left track speed, mm/s (+ forward)")->required();
        c->add_option("--right", *r, "Right track speed, mm/s")->required();
        addWait(c, wait);
        setAction(c, [=] {
            return runDrive(*options, {{"mode", "basic"}, {"left_mm_s", *l}, {"right_mm_s", *r}},
                            *wait);
        });
    }
    {
        auto* c = drive->add_subcommand(
            "straight", "Mode 2 (or 3 with --distance): straight forward (+) or backward (-)");
        auto v = std::make_shared<double>();
        auto d = std::make_shared<std::optional<double>>();
        auto wait = std::make_shared<bool>(false);
        c->add_option("--speed", *v, "Speed, mm/s (+ forward, - backward)")->required();
        c->add_option("--distance", *d, "Distance, mm (its absolute value)");
        addWait(c, wait);
        setAction(c, [=] {
            json j = {{"mode", "straight"}, {"speed_mm_s", *v}};
            if (*d)
                j = {{"mode", "straight_distance"}, {"speed_mm_s", *v}, {"distance_mm", **d}};
            return runDrive(*options, j, *wait);
        });
    }
    {
        auto* c = drive->add_subcommand(
            "turn",
            "Mode 4 (or 5 with --angle): a circle; radius > 0 turns right, omega > 0 is CCW");
        auto r = std::make_shared<double>(), w = std::make_shared<double>();
        auto a = std::make_shared<std::optional<double>>();
        auto wait = std::make_shared<bool>(false);
        c->add_option("--radius", *r, "Turn radius, mm (+ right, - left, 0 on the spot)")
            ->required();
        c->add_option("--omega", *w, "Angular speed, deg/s (+ counter-clockwise)")->required();
        c->add_option("--angle", *a, "Stop after this angle, deg (its absolute value)");
        addWait(c, wait);
        setAction(c, [=] {
            json j = {{"mode", "turn"}, {"radius_mm", *r}, {"omega_deg_s", *w}};
            if (*a) {
                j["mode"] = "turn_angle";
                j["angle_deg"] = **a;
            }
            return runDrive(*options, j, *wait);
        });
    }
    {
        auto* c = drive->add_subcommand("arc-to", "Mode 6: to a point (site frame) along an arc");
        auto x = std::make_shared<double>(), y = std::make_shared<double>();
        auto v = std::make_shared<double>(mobility::DriveCommand::kDefaultCruise_mm_s);
        auto wait = std::make_shared<bool>(false);
        c->add_option("--x", *x, "Target X, mm (site frame)")->required();
        c->add_option("--y", *y, "Target Y, mm")->required();
        c->add_option("--speed", *v, "Cruise speed, mm/s")->capture_default_str();
        addWait(c, wait);
        setAction(c, [=] {
            return runDrive(*options,
                            {{"mode", "arc_to"}, {"x_mm", *x}, {"y_mm", *y}, {"speed_mm_s", *v}},
                            *wait);
        });
    }
    {
        auto* c = drive->add_subcommand(
            "face", "Mode 7: turn to face a point (or turn the tail to it), then drive to it");
        auto x = std::make_shared<double>(), y = std::make_shared<double>();
        auto r = std::make_shared<std::optional<double>>();
        auto v = std::make_shared<double>(mobility::DriveCommand::kDefaultCruise_mm_s);
        auto w = std::make_shared<double>(mobility::DriveCommand::kDefaultFaceOmega_deg_s);
        auto tail = std::make_shared<bool>(false);
        auto wait = std::make_shared<bool>(false);
        c->add_option("--x", *x, "Target X, mm (site frame)")->required();
        c->add_option("--y", *y, "Target Y, mm")->required();
        c->add_option("--radius", *r, "Turn radius, mm (default: the minimum turn radius)");
        c->add_option("--speed", *v, "Cruise speed, mm/s")->capture_default_str();
        c->add_option("--omega", *w, "Turn rate, deg/s")->capture_default_str();
        c->add_flag("--tail-first", *tail, "Back up to the target (to rewind the tether)");
        addWait(c, wait);
        setAction(c, [=] {
            json j = {{"mode", "face"},   {"x_mm", *x},        {"y_mm", *y},
                      {"speed_mm_s", *v}, {"omega_deg_s", *w}, {"tail_first", *tail}};
            if (*r)
                j["radius_mm"] = **r;
            return runDrive(*options, j, *wait);
        });
    }
}

}  // namespace rosa::cli
