#pragma once
// One simulated world (hub, rosad --sim, the PTU simulator on a pty, the two cameras) with
// the tracker's end of the links: a hub client, the real PTU driver on the world's pty and
// the marker board through the hub. The tracking tests build on it.

#include <memory>
#include <string>

#include "rosa/hub/client.h"
#include "rosa/marker_client/hub_link.h"
#include "rosa/mission/sim_world.h"
#include "rosa/ptu/driver.h"
#include "rosa/testing/thesis_calibration.h"

namespace rosa::testing {

// `name` is the tracker's hub module name: rosad takes fixes only from its fix_sources
// ("lander-tracker", the mission's own, by default), so the tests use that name.
struct WorldRig {
    WorldRig(rosad::SitePose roverStart, const std::string& secret, const std::string& name,
             camera::SimulatedCameraOptions cameras = {}) {
        mission::SimWorldOptions o;
        o.cameras = cameras;
        o.calibration = thesisCalibration();
        o.secret = secret;
        o.roverStart = roverStart;
        world = std::make_unique<mission::SimWorld>(o);
        hub::ClientOptions c;
        c.hub = world->hubEndpoint();
        c.secret = secret;
        c.moduleName = name;
        client = std::make_unique<hub::Client>(c);
        client->connect();
        ptu = ptu::Driver::openPort(world->ptuDevice());
        marker = std::make_unique<marker_client::HubMarkerLink>(*client);
    }
    std::unique_ptr<mission::SimWorld> world;
    std::unique_ptr<hub::Client> client;
    std::unique_ptr<ptu::Driver> ptu;
    std::unique_ptr<marker_client::HubMarkerLink> marker;
};

}  // namespace rosa::testing
