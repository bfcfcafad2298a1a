rosa_test(NAME gui_marker GUI SOURCES marker_control_test.cpp
          LINK rosa_marker_window rosa::rosad_marker rosa::hub rosa::marker Qt5::Test LABELS marker gui)
