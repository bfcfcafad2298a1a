rosa_test(NAME serial SOURCES serial_test.cpp LINK rosa::serial LABELS serial TIMEOUT 60)
