# rosad's core (README.md): the configuration, the daemon loop, the module interface and
# the registry that picks modules by the configuration. No module lives here: each is a
# library of its own (libs/rosad_marker, libs/rosad_mobility, libs/rosad_camera).
rosa_library(NAME rosad
  SOURCES src/config.cpp src/daemon.cpp src/module_registry.cpp
  PUBLIC rosa::core rosa::hub nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog)
