rosa_test(NAME rosad_marker SOURCES marker_module_test.cpp
          LINK rosa::rosad_marker rosa::hub rosa::marker LABELS rosad marker)
# The in-process hub and bounded wait shared by rosad's tests.
target_include_directories(test_rosad_marker PRIVATE ${PROJECT_SOURCE_DIR}/tests/rosad)
