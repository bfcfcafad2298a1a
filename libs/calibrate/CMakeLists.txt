rosa_library(NAME calibrate
  SOURCES src/board.cpp src/model.cpp src/calibrate.cpp src/ptu.cpp src/predict.cpp
          src/views.cpp src/live_capture.cpp src/opencv_sample.cpp
  PUBLIC rosa::calib rosa::frames rosa::capture rosa::camera rosa::ptu rosa::scene
         Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core
  PRIVATE rosa::core opencv_calib3d opencv_imgproc opencv_imgcodecs)
