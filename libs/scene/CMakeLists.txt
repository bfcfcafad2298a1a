rosa_library(NAME scene
  SOURCES src/renderer.cpp src/field.cpp src/rover_camera.cpp src/chessboard.cpp
  PUBLIC rosa::calib rosa::frames rosa::capture Eigen3::Eigen nlohmann_json::nlohmann_json
         opencv_core
  PRIVATE opencv_imgproc opencv_calib3d)
