# The tracking system (thesis chapter 5): the follow step and the stop-track-localize
# procedure. The marker board comes in as a rosa::marker_client link.
rosa_library(NAME tracking
  SOURCES src/follow.cpp src/tracker.cpp src/fix.cpp
  PUBLIC rosa::camera rosa::stereo rosa::capture rosa::ptu rosa::marker_client rosa::hub
         rosa::core nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog)
