rosa_library(NAME capture
  SOURCES src/capture_set.cpp
  PUBLIC rosa::core opencv_core nlohmann_json::nlohmann_json
  PRIVATE opencv_imgcodecs)
