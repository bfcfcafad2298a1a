rosa_library(NAME stereo
  SOURCES src/triangulate.cpp src/localizer.cpp
  PUBLIC rosa::calib rosa::frames rosa::leds rosa::capture Eigen3::Eigen nlohmann_json::nlohmann_json)
