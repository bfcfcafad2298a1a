rosa_test(NAME rosad_mobility
  SOURCES module_test.cpp
  LINK rosa::rosad_mobility
  LABELS mobility rosad)
# `rosa rover` as a separate process against the module over a real hub.
rosa_test(NAME rover_cli
  SOURCES cli_test.cpp
  LINK rosa::rosad_mobility
  LABELS mobility rosad)
add_dependencies(test_rover_cli rosa)
target_compile_definitions(test_rover_cli PRIVATE ROSA_PROGRAM="$<TARGET_FILE:rosa>")
