rosa_test(NAME scene SOURCES renderer_test.cpp LINK rosa::scene LABELS localization)
