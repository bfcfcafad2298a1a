rosa_test(NAME camera_client
  SOURCES image_store_test.cpp camera_client_test.cpp
  LINK rosa::camera_client rosa::rosad_camera rosa::rosad rosa::hub
  LABELS camera)
