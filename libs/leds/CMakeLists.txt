rosa_library(NAME leds
  SOURCES src/detector.cpp
  PUBLIC opencv_core
  PRIVATE opencv_imgproc)
