#include "rosa/mission/sim_world.h"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "rosa/rosad_marker/marker_module.h"
#include "rosa/rosad_mobility/mobility_module.h"

namespace rosa::mission {

using namespace std::chrono_literals;

SimWorld::SimWorld(SimWorldOptions options, Clock& clock)
    : options_(std::move(options)), clock_(clock) {
    if (options_.field)
        field_ = scene::drawFieldWorld(options_.calibration, *options_.field);  // validates
    hub::ServerOptions hubOptions;
    hubOptions.listen = options_.hub;
    hubOptions.secret = options_.secret;
    hub_ = std::make_unique<hub::Server>(hubOptions);
    hub_->start();

    ptu::SimulatorConfig ptuConfig;
    if (field_) {
        ptuConfig.panZeroDeg = field_->panZeroDeg;
        ptuConfig.tiltZeroDeg = field_->tiltZeroDeg;
    }
    ptu_ = std::make_unique<ptu::Simulator>(ptuConfig, clock_, options_.ptuLink);

    rosad::DaemonConfig config;
    config.hub = {"127.0.0.1", hub_->port()};
    config.name = "rosad";
    config.simulate = true;
    config.modules = {
        {"mobility",
         {{"start_pose",
           {{"x_mm", options_.roverStart.xMm},
            {"y_mm", options_.roverStart.yMm},
            {"heading_deg", options_.roverStart.headingDeg}}},
          {"simulation",
           {{"left_slip", options_.leftSlip},
            {"right_slip", options_.rightSlip},
            {"seed", options_.seed}}}}},
        {"marker", nlohmann::json::object()},
    };
    rosad_ = std::make_unique<rosad::Daemon>(config, options_.secret, clock_);
    rosad_->addModule(rosad_marker::makeMarkerModule());
    rosad_->addModule(rosad_mobility::makeMobilityModule());
    rosadThread_ = std::thread([this] {
        try {
            rosad_->run();
        } catch (const std::exception& e) {
            spdlog::error("sim: rosad stopped: {}", e.what());
        }
    });
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!rosad_->running()) {
        if (std::chrono::steady_clock::now() > deadline) {
            rosad_->requestStop();
            rosadThread_.join();
            throw std::runtime_error("sim: rosad did not start within 10 s");
        }
        std::this_thread::sleep_for(5ms);  // start-up of real threads, not a test's wait
    }

    renderer_ = field_ ? std::make_shared<scene::Renderer>(field_->cameras, options_.realism,
                                                           field_->asBuilt)
                       : std::make_shared<scene::Renderer>(options_.calibration, options_.realism);
    sampler_ = std::make_unique<camera::WorldSampler>([this] { return probe(); }, clock_);
    camera::SimulatedCameraOptions left = options_.cameras, right = options_.cameras;
    left.seed = options_.seed * 2 + 1;
    right.seed = options_.seed * 2 + 2;
    if (field_) {
        left.webcam = field_->left;
        right.webcam = field_->right;
    }
    left_ = std::make_unique<camera::SimulatedCamera>(capture::Camera::Left, renderer_, *sampler_,
                                                      left);
    right_ = std::make_unique<camera::SimulatedCamera>(capture::Camera::Right, renderer_, *sampler_,
                                                       right);
}

SimWorld::~SimWorld() {
    left_.reset();
    right_.reset();
    sampler_.reset();
    if (rosad_) {
        rosad_->requestStop();
        if (rosadThread_.joinable())
            rosadThread_.join();
    }
    rosad_.reset();
    ptu_.reset();
    if (hub_)
        hub_->stop();
}

Endpoint SimWorld::hubEndpoint() const {
    return {"127.0.0.1", hub_->port()};
}

void SimWorld::stopRover() {
    rosad_->requestStop();
    if (rosadThread_.joinable())
        rosadThread_.join();
}

std::optional<rosad::SitePose> SimWorld::trueRoverPose() const {
    return rosad_->simulatedRover().truePose();
}

Eigen::Vector3d SimWorld::trueLedBase(rosa::Led led) const {
    const auto pose = trueRoverPose();
    scene::RoverPose p;
    if (pose) {
        p.xMm = pose->xMm;
        p.yMm = pose->yMm;
        p.headingDeg = pose->headingDeg;
    }
    p.ledHeightMm = options_.ledHeightMm;
    return renderer_->ledBase(p, led);
}

camera::WorldState SimWorld::probe() const {
    camera::WorldState state;
    const auto pose = rosad_->simulatedRover().truePose();
    state.roverPresent = pose.has_value();
    if (pose) {
        state.rover.xMm = pose->xMm;
        state.rover.yMm = pose->yMm;
        state.rover.headingDeg = pose->headingDeg;
    }
    state.rover.ledHeightMm = options_.ledHeightMm;
    const rosad::SimulatedLeds leds = rosad_->simulatedRover().leds();
    for (std::size_t i = 0; i < leds.size(); ++i) {
        state.leds[rosa::kAllLeds[i]] = {leds[i].on && leds[i].brightness > 0,
                                         leds[i].lightFraction()};
    }
    // The angles the PTU has really reached, from its positions, resolution and (field)
    // encoder zeros.
    const ptu::SimulatorState s = ptu_->state();
    state.ptu.panDeg = s.panDeg;
    state.ptu.tiltDeg = s.tiltDeg;
    return state;
}

}  // namespace rosa::mission
