rosa_test(NAME calib SOURCES calibration_test.cpp LINK rosa::calib rosa::core LABELS localization)
