rosa_test(NAME rosad_mobility
  SOURCES module_test.cpp
  LINK rosa::rosad_mobility
  LABELS mobility rosad)
