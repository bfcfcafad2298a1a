rosa_test(NAME scene SOURCES renderer_test.cpp ground_test.cpp field_test.cpp LINK rosa::scene LABELS localization)
