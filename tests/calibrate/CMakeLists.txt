rosa_test(NAME calibrate
  SOURCES board_test.cpp mono_stereo_test.cpp ptu_test.cpp live_capture_test.cpp
  LINK rosa::calibrate rosa::scene rosa::core
  LABELS calibration)
rosa_test(NAME calibrate_cli
  SOURCES cli_test.cpp
  LINK rosa::calib nlohmann_json::nlohmann_json
  LABELS calibration TIMEOUT 120)
add_dependencies(test_calibrate_cli rosa)
