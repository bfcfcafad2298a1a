# The ground side of the rover's mobility: its hub command protocol (command ids,
# keep-alives, reply matching, time-outs, status) once, for the CLI, the Ground Station and
# the tracker. No Qt, no engine.
rosa_library(NAME mobility_client
  SOURCES src/mobility_client.cpp
  PUBLIC rosa::mobility_protocol rosa::hub rosa::core nlohmann_json::nlohmann_json)
