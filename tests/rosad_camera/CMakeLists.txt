rosa_test(NAME rosad_camera
  SOURCES rover_camera_test.cpp camera_module_test.cpp
          cli_test.cpp
  LINK rosa::rosad_camera rosa::rosad_marker rosa::camera_protocol rosa::scene rosa::rosad
       rosa::hub rosa::marker opencv_imgcodecs
  LABELS camera)
target_compile_definitions(test_rosad_camera PRIVATE ROSA_CLI_PATH="$<TARGET_FILE:rosa>")
add_dependencies(test_rosad_camera rosa)
