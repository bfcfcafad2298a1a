# One simulated world (the hub, rosad with simulated tracks and marker board, the PTU on a
# pty, the two lander cameras) and the mission that drives the rover through it, tracking
# and localizing at every stop, with its report.
rosa_library(NAME mission
  SOURCES src/routes.cpp src/sim_world.cpp src/mission.cpp src/route_runner.cpp src/report.cpp
  PUBLIC rosa::tracking rosa::marker_client rosa::mobility_client rosa::camera rosa::rosad rosa::hub rosa::ptu rosa::scene
         rosa::calib rosa::core nlohmann_json::nlohmann_json
  PRIVATE rosa::rosad_marker rosa::rosad_mobility spdlog::spdlog)
