# The lander cameras' seam: one frame source, three implementations (a V4L2 webcam through
# OpenCV, the simulated cameras of the world, replay of recorded capture sets).
rosa_library(NAME camera
  SOURCES src/frame_source.cpp src/v4l2_camera.cpp src/world_sampler.cpp
          src/simulated_camera.cpp src/replay_camera.cpp
  PUBLIC rosa::core rosa::scene rosa::capture rosa::frames opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio spdlog::spdlog)
