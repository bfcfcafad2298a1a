rosa_library(NAME capture
  SOURCES src/capture_set.cpp
  PUBLIC opencv_core nlohmann_json::nlohmann_json
  PRIVATE rosa::core opencv_imgcodecs)
