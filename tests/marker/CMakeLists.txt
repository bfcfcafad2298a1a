rosa_test(NAME marker SOURCES protocol_test.cpp driver_test.cpp LINK rosa::marker LABELS marker)
rosa_test(NAME marker_cli SOURCES cli_test.cpp LINK nlohmann_json::nlohmann_json LABELS marker)
add_dependencies(test_marker_cli rosa)
# The program's own path, so the test does not depend on the environment ctest sets.
target_compile_definitions(test_marker_cli PRIVATE ROSA_CLI_PATH="$<TARGET_FILE:rosa>")
