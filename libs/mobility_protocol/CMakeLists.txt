# The mobility messages on the hub, shared by the rover (libs/mobility, rosad) and the
# ground (libs/mobility_client, the CLI, the Ground Station, tracking): message ids,
# payload types (poses, drive commands, parameters, status, replies, fixes), their JSON and
# input ranges. No engine, no CAN, no hub client.
rosa_library(NAME mobility_protocol
  SOURCES src/messages.cpp src/drive_command.cpp src/parameters.cpp src/limits.cpp
  PUBLIC nlohmann_json::nlohmann_json)
