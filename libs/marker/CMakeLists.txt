# The marker board: its serial protocol (one source for driver and simulator), the board
# model and simulator, the driver, the worker thread, and the hub message payloads
# (README.md). The ground side's link to the board is libs/marker_client; Marker Control's
# controller is libs/marker_control.
rosa_library(NAME marker
  SOURCES src/protocol.cpp src/board.cpp src/simulator.cpp src/driver.cpp src/messages.cpp
          src/worker.cpp
  PUBLIC rosa::core rosa::serial nlohmann_json::nlohmann_json spdlog::spdlog)
