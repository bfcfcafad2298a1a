rosa_test(NAME leds SOURCES detector_test.cpp LINK rosa::leds opencv_imgproc LABELS localization)
