#include "rosa/rosad_mobility/mobility_module.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "rosa/core/message_types.h"
#include "rosa/hub/client.h"
#include "rosa/hub/message.h"
#include "rosa/mobility/protocol.h"
#include "rosa/rosad/wire_text.h"
#include "rosa/rosad_mobility/module_config.h"

namespace rosa::rosad_mobility {
namespace {

using rosad::Module;
using rosad::ModuleContext;
using rosad::SimulatedRover;
using rosad::SitePose;

using nlohmann::json;
namespace proto = mobility::protocol;

// Text from the wire is echoed in replies and the log: invalid UTF-8 becomes U+FFFD rather
// than an exception (nlohmann's type_error 316) that would swallow the reply.
using rosad::dumpSafe;

std::string watchdogText(const std::optional<Duration>& timeout) {
    if (!timeout)
        return "off";
    return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(*timeout).count()) +
           " ms";
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names)
        out += (out.empty() ? "" : ", ") + n;
    return out;
}

class MobilityModule final : public Module {
  public:
    std::string name() const override { return "mobility"; }

    std::vector<std::uint16_t> handledMajors() const override {
        return {msg::MobilityCommand, msg::KeepAlive, msg::Localization};
    }

    std::vector<hub::Service> services() const override {
        using Role = hub::Service::Role;
        return {
            {msg::MobilityCommand, 0, Role::Accepts, "drive modes, stop, parameters (mobility)"},
            {msg::KeepAlive, proto::Alive, Role::Accepts, "ground link keep-alive (watchdog)"},
            {msg::Localization, 0, Role::Accepts, "rover pose fixes from the lander"},
            {msg::MobilityStatus, proto::StatusReport, Role::Provides, "rover pose and speeds"},
            {msg::MobilityReply, 0, Role::Provides, "answers to mobility commands"},
        };
    }

    void start(ModuleContext& context) override {
        config_ = parseMobilityConfig(context.config);
        hub_ = &context.hub;
        clock_ = &context.clock;
        if (context.simulate) {
            auto sim =
                std::make_unique<mobility::SimulatedTrackDrive>(context.clock, config_.simulation);
            simulatedRover_ = context.simulatedRover;
            if (simulatedRover_) {
                mobility::SimulatedTrackDrive* tracks = sim.get();
                simulatedRover_->setPoseSource([tracks] {
                    const mobility::Pose p = tracks->truePose();
                    return SitePose{p.x_mm, p.y_mm, p.heading_rad * 180.0 / mobility::kPi};
                });
            }
            drive_ = std::move(sim);
        } else {
            drive_ = std::make_unique<mobility::SocketCanTrackDrive>(context.clock, config_.can);
        }
        engine_ =
            std::make_unique<mobility::MobilityEngine>(*drive_, context.clock, config_.engine);
        // Localization fixes are published by the LED tracker; commands come unicast.
        hub_->subscribe({msg::Localization, std::nullopt, ""});
        nextStatus_ = context.clock.now();
        spdlog::info(
            "mobility: {} ready; start pose ({}, {}) mm heading {} deg in the site frame; tether "
            "reach {} mm around the lander; watchdog {}; fixes taken from {}",
            drive_->info().description, config_.engine.start.x_mm, config_.engine.start.y_mm,
            mobility::radToDeg(config_.engine.start.heading_rad), config_.engine.geofence.reach_mm,
            watchdogText(config_.engine.watchdog_timeout), joined(config_.fix_sources));
        if (!config_.engine.watchdog_timeout)
            spdlog::warn(
                "mobility: the watchdog is off (watchdog_timeout_ms \"off\"): a lost ground "
                "link does not stop a drive until the hub connection itself drops");
    }

    void handle(const hub::Message& message) override {
        if (!engine_)
            return;
        if (message.major == msg::Localization) {
            handleLocalization(message);
            return;
        }
        if (message.major == msg::KeepAlive) {
            handleKeepAlive(message);
            return;
        }
        // Commands never feed the watchdog (refused and malformed ones least of all): only
        // keep-alives from the module that commands the drive do.
        json body;
        try {
            body = json::parse(message.payloadText());
            if (!body.is_object())
                throw std::invalid_argument("the payload is not a JSON object");
        } catch (const std::exception& e) {
            reply(message, proto::Refused, 0,
                  std::string("malformed command payload: ") + e.what());
            return;
        }
        std::uint64_t id = 0;
        if (body.contains("command_id")) {
            if (!body["command_id"].is_number_unsigned()) {
                reply(message, proto::Refused, 0, "command_id must be a non-negative integer");
                return;
            }
            id = body["command_id"].get<std::uint64_t>();
        }
        handleCommand(message, id, body);
    }

    void tick(TimePoint now) override {
        if (!engine_)
            return;
        for (const auto& e : engine_->tick()) {
            auto it = owners_.find(e.command_id);
            const std::string to = it == owners_.end() ? std::string() : it->second;
            if (it != owners_.end())
                owners_.erase(it);
            publishReply(to, e.succeeded ? proto::Done : proto::Stopped, e.command_id, "drive",
                         e.reason);
            if (!e.succeeded)
                spdlog::warn("mobility: command {} ended: {}", e.command_id, e.reason);
        }
        if (now >= nextStatus_) {
            publishStatus();
            nextStatus_ += config_.status_period;
            if (nextStatus_ <= now)
                nextStatus_ = now + config_.status_period;
        }
    }

    void stop() override {
        if (engine_)
            engine_->stop(mobility::StopCause::Shutdown, "stopped: the daemon is shutting down");
        if (drive_)
            drive_->stop();
        if (simulatedRover_)
            simulatedRover_->setPoseSource(nullptr);  // the tracks it reads may go next
    }

    void linkChanged(bool lost) override {
        if (!engine_)
            return;
        if (lost)
            spdlog::warn("mobility: hub link lost: stopping the tracks");
        engine_->linkChanged(lost);
    }

  private:
    void handleKeepAlive(const hub::Message& message) {
        // Well formed: minor Alive with an empty payload, from the module whose drive
        // command runs (a keep-alive from anyone else proves nothing about that link).
        if (message.minor != proto::Alive || !message.payload.empty())
            return;
        if (driver_.empty() || message.senderName != driver_)
            return;
        engine_->keepAlive();
    }

    void handleLocalization(const hub::Message& message) {
        // Only the configured localizers' fixes (fix_sources): anyone else on the hub is
        // refused without a reply (a stranger's flood must not make rosad talk).
        if (std::find(config_.fix_sources.begin(), config_.fix_sources.end(), message.senderName) ==
            config_.fix_sources.end()) {
            warnFixRefused(message.senderName, "the module is not one of fix_sources (" +
                                                   joined(config_.fix_sources) + ")");
            return;
        }
        std::string refusal;
        try {
            const auto fix = proto::localizationFromJson(json::parse(message.payloadText()));
            const TimePoint measured =
                clock_->now() -
                std::chrono::duration_cast<Duration>(
                    std::chrono::duration<double, std::milli>(fix.age_ms.value_or(0)));
            const auto r = engine_->positionFix(fix.x_mm, fix.y_mm, fix.heading_rad, measured);
            if (!r.ok)
                refusal = r.reason;
        } catch (const std::exception& e) {
            refusal = e.what();
        }
        if (!refusal.empty()) {
            warnFixRefused(message.senderName, refusal);
            // The localizer hears why (its rate is its own frame rate, bounded).
            publishReply(message.senderName, proto::Refused, 0, "localization", refusal);
        }
    }

    // At most one line per kFixWarnPeriod, counting the ones it held back: a tracker gone
    // wrong must not fill the rover's log.
    void warnFixRefused(const std::string& from, const std::string& reason) {
        const TimePoint now = clock_->now();
        if (lastFixWarn_ && now - *lastFixWarn_ < kFixWarnPeriod) {
            ++fixWarnsHeldBack_;
            return;
        }
        spdlog::warn(
            "mobility: refused a localization fix from {}: {} ({} more refused since "
            "the last such line)",
            dumpSafe(from), dumpSafe(reason), fixWarnsHeldBack_);
        fixWarnsHeldBack_ = 0;
        lastFixWarn_ = now;
    }

    void handleCommand(const hub::Message& message, std::uint64_t id, const json& body) {
        using mobility::MobilityEngine;
        MobilityEngine::Result result;
        switch (message.minor) {
            case proto::Stop:
                // Acted on here, in the read, not in the next tick.
                engine_->stop(
                    mobility::StopCause::Operator,
                    "stopped by " + (message.senderName.empty() ? std::string("the operator")
                                                                : message.senderName));
                break;
            case proto::Start:
                result = engine_->activate();
                break;
            case proto::Drive:
                try {
                    const auto command = mobility::driveCommandFromJson(body);
                    result = engine_->drive(command, id);
                    if (result.ok) {
                        owners_[id] = message.senderName;
                        driver_ = message.senderName;
                    }
                } catch (const std::exception& e) {
                    result = {false, e.what()};
                }
                break;
            case proto::SetParameters:
                try {
                    if (!body.contains("parameters"))
                        throw std::invalid_argument("set_parameters needs \"parameters\"");
                    result = engine_->setParameters(mobility::parametersFromJson(
                        body["parameters"], engine_->config().parameters));
                } catch (const std::exception& e) {
                    result = {false, e.what()};
                }
                break;
            case proto::SetAccelerations:
                try {
                    if (!body.contains("accelerations"))
                        throw std::invalid_argument("set_accelerations needs \"accelerations\"");
                    result = engine_->setAccelerations(mobility::accelerationsFromJson(
                        body["accelerations"], engine_->config().accelerations));
                } catch (const std::exception& e) {
                    result = {false, e.what()};
                }
                break;
            case proto::GetConfig: {
                const auto& c = engine_->config();
                json config{{"to", message.senderName},
                            {"command_id", id},
                            {"command", "get_config"},
                            {"parameters", mobility::toJson(c.parameters)},
                            {"accelerations", mobility::toJson(c.accelerations)},
                            {"geofence",
                             {{"centre_x_mm", c.geofence.centre_x_mm},
                              {"centre_y_mm", c.geofence.centre_y_mm},
                              {"reach_mm", c.geofence.reach_mm}}},
                            {"watchdog_timeout_ms",
                             c.watchdog_timeout
                                 ? json(std::chrono::duration_cast<std::chrono::milliseconds>(
                                            *c.watchdog_timeout)
                                            .count())
                                 : json("off")},
                            {"fix_sources", config_.fix_sources},
                            {"max_track_speed_mm_s", c.limits.max_track_speed_mm_s},
                            {"arrival_tolerance_mm", c.limits.arrival_tolerance_mm}};
                hub_->publish(msg::MobilityReply, proto::Config,
                              hub::Message::bytes(dumpSafe(config)), hub::Delivery::Reliable);
                return;
            }
            case proto::SetPose:
                try {
                    for (const char* k : {"x_mm", "y_mm", "heading_deg"})
                        if (!body.contains(k) || !body[k].is_number() ||
                            !std::isfinite(body[k].get<double>()))
                            throw std::invalid_argument(std::string("set_pose needs the number ") +
                                                        k);
                    result =
                        engine_->setPose({body["x_mm"].get<double>(), body["y_mm"].get<double>(),
                                          mobility::degToRad(body["heading_deg"].get<double>())});
                } catch (const std::exception& e) {
                    result = {false, e.what()};
                }
                break;
            case proto::Relocalize:
                engine_->relocalize();
                spdlog::info("mobility: relocalize from {}: the next fix is taken as it is",
                             dumpSafe(message.senderName));
                break;
            default:
                result = {false,
                          "unknown mobility command minor type " + std::to_string(message.minor)};
        }
        reply(message, result.ok ? proto::Accepted : proto::Refused, id, result.reason);
        if (!result.ok)
            spdlog::info("mobility: refused {} from {}: {}", proto::commandName(message.minor),
                         dumpSafe(message.senderName), dumpSafe(result.reason));
        if (message.minor == proto::Stop)
            publishStatus();
    }

    void reply(const hub::Message& to, std::uint16_t minor, std::uint64_t id,
               const std::string& reason) {
        publishReply(to.senderName, minor, id, proto::commandName(to.minor), reason);
    }

    void publishReply(const std::string& to, std::uint16_t minor, std::uint64_t id,
                      const std::string& command, const std::string& reason) {
        const json body{{"to", to}, {"command_id", id}, {"command", command}, {"reason", reason}};
        // Published, not sent: a slow or gone receiver must never block the rover's loop.
        hub_->publish(msg::MobilityReply, minor, hub::Message::bytes(dumpSafe(body)),
                      hub::Delivery::Reliable);
    }

    void publishStatus() {
        const json status = proto::statusToJson(engine_->status(), config_.engine.geofence);
        hub_->publish(msg::MobilityStatus, proto::StatusReport,
                      hub::Message::bytes(dumpSafe(status)), hub::Delivery::LatestOnly);
    }

    MobilityModuleConfig config_;
    hub::Client* hub_ = nullptr;
    Clock* clock_ = nullptr;
    SimulatedRover* simulatedRover_ = nullptr;
    std::unique_ptr<mobility::TrackDrive> drive_;
    std::unique_ptr<mobility::MobilityEngine> engine_;
    std::map<std::uint64_t, std::string> owners_;
    std::string driver_;  // the module whose drive command was accepted last
    TimePoint nextStatus_{};
    static constexpr Duration kFixWarnPeriod = std::chrono::seconds(10);
    std::optional<TimePoint> lastFixWarn_;
    std::uint64_t fixWarnsHeldBack_ = 0;
};

}  // namespace

std::unique_ptr<rosad::Module> makeMobilityModule() {
    return std::make_unique<MobilityModule>();
}

}  // namespace rosa::rosad_mobility
