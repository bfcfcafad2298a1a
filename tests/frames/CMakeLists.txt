rosa_test(NAME frames SOURCES frames_test.cpp LINK rosa::frames LABELS localization)
