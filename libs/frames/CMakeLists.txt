rosa_library(NAME frames
  SOURCES src/frames.cpp
  PUBLIC rosa::calib Eigen3::Eigen)
