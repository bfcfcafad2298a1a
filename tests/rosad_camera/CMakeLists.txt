rosa_test(NAME rosad_camera
  SOURCES protocol_test.cpp rover_camera_test.cpp image_store_test.cpp camera_module_test.cpp
          cli_test.cpp
  LINK rosa::rosad_camera rosa::camera_protocol rosa::vision_store rosa::scene rosa::rosad
       rosa::hub rosa::marker opencv_imgcodecs
  LABELS camera)
target_compile_definitions(test_rosad_camera PRIVATE ROSA_CLI_PATH="$<TARGET_FILE:rosa>")
add_dependencies(test_rosad_camera rosa)
