rosa_test(NAME localize SOURCES localize_test.cpp LINK rosa::stereo rosa::core LABELS localization)
add_dependencies(test_localize rosa)
