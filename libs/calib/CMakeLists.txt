rosa_library(NAME calib
  SOURCES src/calibration.cpp
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE rosa::core opencv_calib3d)
