# The marker board: its serial protocol (one source for driver and simulator), the board
# model and simulator, the driver, the worker thread, and the hub message payloads.
rosa_library(NAME marker
  SOURCES src/protocol.cpp src/board.cpp src/simulator.cpp src/driver.cpp src/messages.cpp
          src/worker.cpp
  PUBLIC rosa::core rosa::serial nlohmann_json::nlohmann_json spdlog::spdlog)

# Marker Control's controller (QtCore only): what the window shows and tests drive.
rosa_library(NAME marker_control
  SOURCES src/control/controller.cpp include/rosa/marker_control/controller.h
  PUBLIC rosa::marker rosa::hub Qt5::Core)
set_target_properties(rosa_marker_control PROPERTIES AUTOMOC ON)
