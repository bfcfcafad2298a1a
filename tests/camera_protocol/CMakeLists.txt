rosa_test(NAME camera_protocol SOURCES protocol_test.cpp LINK rosa::camera_protocol LABELS camera)
