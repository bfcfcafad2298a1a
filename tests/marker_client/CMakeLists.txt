rosa_test(NAME marker_client SOURCES link_test.cpp
          LINK rosa::marker_client rosa::marker rosa::rosad_marker rosa::rosad rosa::hub
          LABELS marker)
