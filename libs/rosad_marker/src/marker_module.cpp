#include "rosa/rosad_marker/marker_module.h"

#include <spdlog/spdlog.h>

#include <set>

#include "rosa/core/message_types.h"
#include "rosa/marker/messages.h"
#include "rosa/marker/simulator.h"
#include "rosa/marker/worker.h"
#include "rosa/rosad/wire_text.h"
#include "rosa/serial/faults.h"

namespace rosa::rosad_marker {
namespace {

using rosad::Module;
using rosad::ModuleContext;
using rosad::SimulatedLeds;
using rosad::SimulatedRover;

using nlohmann::json;

int intSetting(const json& section, const char* key, int fallback, int low, int high) {
    const auto it = section.find(key);
    if (it == section.end()) {
        return fallback;
    }
    if (!it->is_number_integer() || it->get<long long>() < low || it->get<long long>() > high) {
        throw std::invalid_argument(std::string("marker: \"") + key + "\" must be a whole number " +
                                    std::to_string(low) + ".." + std::to_string(high));
    }
    return it->get<int>();
}

std::string stringSetting(const json& section, const char* key, const std::string& fallback) {
    const auto it = section.find(key);
    if (it == section.end()) {
        return fallback;
    }
    if (!it->is_string()) {
        throw std::invalid_argument(std::string("marker: \"") + key + "\" must be a string");
    }
    return it->get<std::string>();
}

struct Settings {
    marker::WorkerOptions options;
    std::chrono::milliseconds publishPeriod{1000};
    std::string simFaults;
};

Settings parseSettings(const json& section) {
    static const std::set<std::string> known = {
        "enabled",          "port",      "baud", "status_period_ms", "publish_period_ms",
        "reply_timeout_ms", "sim_faults"};
    if (!section.is_object()) {
        throw std::invalid_argument("marker: the section must be a JSON object");
    }
    for (const auto& item : section.items()) {
        if (!known.count(item.key())) {
            throw std::invalid_argument("marker: unknown key \"" + item.key() + "\"");
        }
    }
    Settings s;
    s.options.port = stringSetting(section, "port", "/dev/rosa-marker");
    s.options.baud = intSetting(section, "baud", marker::kBaud, 50, 115200);
    s.options.statusPeriod =
        std::chrono::milliseconds(intSetting(section, "status_period_ms", 1000, 100, 60000));
    s.options.driver.replyTimeout =
        std::chrono::milliseconds(intSetting(section, "reply_timeout_ms", 400, 50, 10000));
    s.publishPeriod =
        std::chrono::milliseconds(intSetting(section, "publish_period_ms", 1000, 100, 60000));
    s.simFaults = stringSetting(section, "sim_faults", "");
    serial::parseFaults(s.simFaults);  // refused here, not first at a --sim start
    return s;
}

class MarkerModule final : public Module {
  public:
    std::string name() const override { return "marker"; }

    std::vector<std::uint16_t> handledMajors() const override { return {msg::MarkerCommand}; }

    std::vector<hub::Service> services() const override {
        using Role = hub::Service::Role;
        return {
            {msg::MarkerCommand, marker::kSetLed, Role::Accepts, "marker board: set an LED"},
            {msg::MarkerCommand, marker::kQueryBoard, Role::Accepts, "marker board: query"},
            {msg::MarkerState, marker::kBoardState, Role::Provides, "marker board state"},
        };
    }

    void start(ModuleContext& context) override {
        const Settings settings = parseSettings(context.config);
        hub_ = &context.hub;
        clock_ = &context.clock;
        marker::WorkerOptions options = settings.options;
        publishPeriod_ = settings.publishPeriod;
        if (context.simulate) {
            marker::SimulatorOptions simulation;
            simulation.faults = serial::parseFaults(settings.simFaults);
            simulator_ = std::make_unique<marker::PtyBoardSimulator>(std::nullopt, simulation,
                                                                     &context.clock);
            options.port = simulator_->devicePath();
            simulatedRover_ = context.simulatedRover;
            if (simulatedRover_) {
                marker::PtyBoardSimulator* board = simulator_.get();
                simulatedRover_->setLedSource([board] {
                    const marker::BoardState state = board->state();
                    SimulatedLeds leds;
                    for (std::size_t i = 0; i < leds.size(); ++i)
                        leds[i] = {state.leds[i].on, state.leds[i].brightness};
                    return leds;
                });
            }
            spdlog::info("marker: simulated board on {}", options.port);
        }
        spdlog::info("marker: board on {} at {} baud", options.port, options.baud);
        worker_ = std::make_unique<marker::BoardWorker>(options, context.clock);
        nextPublish_ = context.clock.now();
    }

    void handle(const hub::Message& message) override {
        marker::BoardRequest request;
        try {
            request = marker::parseBoardRequest(message.minor, message.payloadText());
        } catch (const std::exception& error) {
            // The parser's message may quote the command's bytes: made valid UTF-8, so the
            // refusal is always encoded and sent (rosa/rosad/wire_text.h).
            const std::string why = rosad::validUtf8(error.what());
            spdlog::warn("marker: refused a command from {}: {}",
                         rosad::dumpSafe(message.senderName), why);
            marker::BoardEvent refusal;
            refusal.kind = marker::BoardEvent::Kind::Result;
            refusal.ok = false;
            refusal.error = why;
            refusal.requester = message.senderName;
            const marker::BoardEvent state = worker_->lastState();
            refusal.boardOk = state.boardOk;
            refusal.port = state.port;
            refusal.leds = state.leds;
            answer(refusal);
            return;
        }
        request.requester = message.senderName;
        worker_->submit(std::move(request));
    }

    void tick(TimePoint now) override {
        for (const marker::BoardEvent& event : worker_->takeEvents()) {
            if (event.kind == marker::BoardEvent::Kind::Result) {
                answer(event);
            } else {
                publish(event);
                nextPublish_ = now + publishPeriod_;
            }
        }
        if (now >= nextPublish_) {
            // Latest-only telemetry: a ground module that joins late sees the board at once.
            publish(worker_->lastState());
            nextPublish_ = now + publishPeriod_;
        }
    }

    void stop() override {
        worker_.reset();  // the LEDs stay as they are: the lander still needs to see them
        if (simulatedRover_)
            simulatedRover_->setLedSource(nullptr);  // before the board it reads goes
        simulator_.reset();
    }

    void linkChanged(bool lost) override {
        // The board keeps its LEDs through a link loss (the lander tracks the rover by
        // them); the state is published again as soon as the link is back.
        if (!lost) {
            nextPublish_ = clock_->now();
        }
    }

  private:
    void answer(const marker::BoardEvent& event) {
        if (event.requester.empty()) {
            return;
        }
        const hub::SendStatus status =
            hub_->send(event.requester, msg::MarkerState, marker::kCommandResult,
                       hub::Message::bytes(marker::encodeBoardEvent(event)));
        if (status != hub::SendStatus::Queued) {
            spdlog::warn("marker: result for \"{}\" not delivered: {}", event.requester,
                         hub::toString(status));
        }
    }

    void publish(const marker::BoardEvent& event) {
        hub_->publish(msg::MarkerState, marker::kBoardState,
                      hub::Message::bytes(marker::encodeBoardEvent(event)),
                      hub::Delivery::LatestOnly);
    }

    hub::Client* hub_ = nullptr;
    Clock* clock_ = nullptr;
    SimulatedRover* simulatedRover_ = nullptr;
    std::unique_ptr<marker::PtyBoardSimulator> simulator_;
    std::unique_ptr<marker::BoardWorker> worker_;
    Duration publishPeriod_{};
    TimePoint nextPublish_{};
};

}  // namespace

void checkMarkerConfig(const nlohmann::json& section) {
    parseSettings(section);
}

std::unique_ptr<rosad::Module> makeMarkerModule() {
    return std::make_unique<MarkerModule>();
}

}  // namespace rosa::rosad_marker
