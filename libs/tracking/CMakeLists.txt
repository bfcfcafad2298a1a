# The tracking system (thesis chapter 5): the follow step, the links to the marker board
# and the rover through the hub, and the stop-track-localize procedure.
rosa_library(NAME tracking
  SOURCES src/follow.cpp src/links.cpp src/tracker.cpp src/fix.cpp
  PUBLIC rosa::camera rosa::stereo rosa::capture rosa::ptu rosa::hub rosa::core
         nlohmann_json::nlohmann_json
  PRIVATE rosa::marker rosa::mobility spdlog::spdlog)
