rosa_test(NAME tracking SOURCES follow_test.cpp camera_test.cpp tracker_test.cpp choose_test.cpp
  route_runner_test.cpp
  LINK rosa::mission rosa::tracking rosa::camera LABELS tracking TIMEOUT 300)
