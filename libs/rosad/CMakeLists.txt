# rosad's core (configuration, the daemon loop that hosts modules) and its marker module.
rosa_library(NAME rosad
  SOURCES src/config.cpp src/daemon.cpp src/marker_module.cpp
  PUBLIC rosa::core rosa::hub nlohmann_json::nlohmann_json
  PRIVATE rosa::marker rosa::serial spdlog::spdlog)
