# The rover camera's hub payloads (CameraCommand, CameraImage), shared by rosad's camera
# module and the ground (rosa::camera_client): nlohmann_json only, no OpenCV, no rosad.
rosa_library(NAME camera_protocol
  SOURCES src/protocol.cpp
  PUBLIC nlohmann_json::nlohmann_json)
