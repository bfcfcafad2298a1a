rosa_test(NAME calibrate
  SOURCES board_test.cpp mono_stereo_test.cpp ptu_test.cpp live_capture_test.cpp
          real_photographs_test.cpp
  LINK rosa::calibrate rosa::scene rosa::core opencv_calib3d opencv_imgproc opencv_imgcodecs
  LABELS calibration)
rosa_test(NAME calibrate_cli
  SOURCES cli_test.cpp
  LINK rosa::calib nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc
  LABELS calibration TIMEOUT 120)
add_dependencies(test_calibrate_cli rosa)
