rosa_test(NAME stereo SOURCES triangulate_test.cpp LINK rosa::stereo opencv_calib3d LABELS localization)
