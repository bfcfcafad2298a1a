rosa_test(NAME gui_rosa_vision GUI SOURCES rosa_vision_test.cpp
          LINK rosa_vision_window rosa::rosad_camera rosa::rosad rosa::rosad_mobility rosa::hub
               Qt5::Test
          LABELS camera gui)
