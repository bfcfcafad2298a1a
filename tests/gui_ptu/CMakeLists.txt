rosa_test(NAME gui_ptu GUI SOURCES gui_ptu_test.cpp freshness_test.cpp LINK rosa::ptu_widgets Qt5::Test LABELS ptu gui TIMEOUT 60)
