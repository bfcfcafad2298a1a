rosa_test(NAME camera SOURCES webcam_effects_test.cpp field_report_test.cpp
  LINK rosa::camera rosa::ptu rosa::scene rosa::mission LABELS localization)
