# rosad's camera module (README.md): the rover camera (V4L2, or the simulated view under
# --sim), frames compressed and published on CameraCommand.
rosa_library(NAME rosad_camera
  SOURCES src/frame_source.cpp src/camera_module.cpp
  PUBLIC rosa::rosad rosa::camera_protocol opencv_core
  PRIVATE rosa::scene opencv_imgproc opencv_imgcodecs opencv_videoio spdlog::spdlog)
