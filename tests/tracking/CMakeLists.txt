rosa_test(NAME tracking SOURCES follow_test.cpp camera_test.cpp tracker_test.cpp choose_test.cpp
  route_runner_test.cpp mission_report_test.cpp
  LINK rosa::mission rosa::tracking rosa::camera LABELS tracking TIMEOUT 300)
add_dependencies(test_tracking rosa)
target_compile_definitions(test_tracking PRIVATE ROSA_CLI_PATH="$<TARGET_FILE:rosa>")
