# rosad's marker-board module (README.md): MarkerCommand in, the board over serial, MarkerState out.
rosa_library(NAME rosad_marker
  SOURCES src/marker_module.cpp
  PUBLIC rosa::rosad
  PRIVATE rosa::marker rosa::serial spdlog::spdlog)
