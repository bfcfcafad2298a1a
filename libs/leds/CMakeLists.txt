rosa_library(NAME leds
  SOURCES src/detector.cpp
  PUBLIC opencv_core
  PRIVATE Eigen3::Eigen opencv_imgproc)
