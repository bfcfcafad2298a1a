#pragma once
// One simulated world in one process (`rosa sim`, `rosa mission --sim`): the hub, rosad with
// its simulated tracks (with unmodelled slip) and marker board, the PTU-46 simulator on a
// pseudo-terminal, and the two lander cameras rendered from what those really do. The
// rover's true pose, the LEDs the board really lights and the angles the PTU has really
// reached all feed the cameras; the truth is read here, never sent over the hub.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "rosa/calib/calibration.h"
#include "rosa/camera/simulated_camera.h"
#include "rosa/camera/world_sampler.h"
#include "rosa/core/clock.h"
#include "rosa/core/endpoint.h"
#include "rosa/hub/server.h"
#include "rosa/ptu/simulator.h"
#include "rosa/rosad/daemon.h"
#include "rosa/rosad/simulated_rover.h"
#include "rosa/scene/field.h"
#include "rosa/scene/renderer.h"

namespace rosa::mission {

struct SimWorldOptions {
    calib::Calibration calibration;
    Endpoint hub{"127.0.0.1", 0};                  // port 0: any free port
    std::string secret;                            // the hub's secret (16 bytes or more)
    std::optional<std::filesystem::path> ptuLink;  // a symlink to the PTU's pty
    rosad::SitePose roverStart{-1500, 0, 180};
    // The true tracks differ from what rosad assumes: slip it does not model.
    double leftSlip = 0.03, rightSlip = 0.01;
    camera::SimulatedCameraOptions cameras;
    scene::Realism realism;
    double ledHeightMm = 250;
    unsigned seed = 1;
    // A field world (docs/simulation.md): the hardware differs from `calibration` by these
    // effects, drawn once from their seed. Empty: the nominal world, exactly the model.
    std::optional<scene::FieldEffects> field;
};

class SimWorld {
  public:
    // Starts everything and waits until rosad runs. Throws with the part that failed.
    explicit SimWorld(SimWorldOptions options, Clock& clock = SteadyClock::instance());
    ~SimWorld();
    SimWorld(const SimWorld&) = delete;
    SimWorld& operator=(const SimWorld&) = delete;

    Endpoint hubEndpoint() const;
    const std::string& secret() const { return options_.secret; }
    std::string ptuDevice() const { return ptu_->devicePath(); }
    camera::SimulatedCamera& leftCamera() { return *left_; }
    camera::SimulatedCamera& rightCamera() { return *right_; }
    const calib::Calibration& calibration() const { return options_.calibration; }
    // The field world drawn (empty in the nominal world). Truth: evaluation and tests only.
    const std::optional<scene::FieldWorld>& fieldWorld() const { return field_; }

    // Ground truth, for evaluation and tests only.
    std::optional<rosad::SitePose> trueRoverPose() const;
    // Where the LED really is, base frame (mm): in a field world off the board's layout.
    Eigen::Vector3d trueLedBase(rosa::Led led) const;
    ptu::SimulatorState ptuState() const { return ptu_->state(); }
    // Stops rosad (as if it were killed): the link to the rover is gone.
    void stopRover();

  private:
    camera::WorldState probe() const;

    SimWorldOptions options_;
    Clock& clock_;
    std::optional<scene::FieldWorld> field_;
    std::unique_ptr<hub::Server> hub_;
    std::unique_ptr<ptu::Simulator> ptu_;
    std::unique_ptr<rosad::Daemon> rosad_;
    std::thread rosadThread_;
    std::shared_ptr<scene::Renderer> renderer_;
    std::unique_ptr<camera::WorldSampler> sampler_;
    std::unique_ptr<camera::SimulatedCamera> left_, right_;
};

}  // namespace rosa::mission
