# The rover camera: the hub payloads (shared with the ground), the frame sources (V4L2,
# simulated) and rosad's camera module (picked up by apps/rosad with if(TARGET ...)).
rosa_library(NAME camera_protocol
  SOURCES src/protocol.cpp
  PUBLIC nlohmann_json::nlohmann_json)
rosa_library(NAME rosad_camera
  SOURCES src/frame_source.cpp src/camera_module.cpp
  PUBLIC rosa::camera_protocol rosa::rosad rosa::hub rosa::core opencv_core
  PRIVATE rosa::scene opencv_imgproc opencv_imgcodecs opencv_videoio spdlog::spdlog)
