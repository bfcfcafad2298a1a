rosa_test(NAME rosad SOURCES daemon_test.cpp module_registry_test.cpp process_test.cpp
          LINK rosa::rosad rosa::hub rosa::marker LABELS rosad)
target_compile_definitions(test_rosad PRIVATE ROSA_SOURCE_DIR_FOR_TESTS="${PROJECT_SOURCE_DIR}"
                           ROSAD_PATH="$<TARGET_FILE:rosad>")
add_dependencies(test_rosad rosad)
