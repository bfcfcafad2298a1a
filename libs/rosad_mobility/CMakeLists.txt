# rosad's mobility module (README.md): the track drives through rosa::mobility's engine,
# MobilityCommand / KeepAlive / Localization in, MobilityStatus and replies out.
rosa_library(NAME rosad_mobility
  SOURCES src/mobility_module.cpp src/config.cpp
  PUBLIC rosa::rosad rosa::mobility
  PRIVATE spdlog::spdlog)
