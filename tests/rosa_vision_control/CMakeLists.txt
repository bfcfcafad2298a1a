# The controller alone (no window): a test drives it as the window would.
rosa_test(NAME rosa_vision_control GUI SOURCES controller_test.cpp
          LINK rosa::rosa_vision_control rosa::camera_protocol rosa::hub Qt5::Test
          LABELS camera)
if(TARGET test_rosa_vision_control)  # not without the GUI
  target_include_directories(test_rosa_vision_control PRIVATE ${PROJECT_SOURCE_DIR}/tests/camera_client)
endif()
