rosa_test(NAME localize SOURCES localize_test.cpp LINK rosa::stereo rosa::core opencv_imgcodecs
          opencv_imgproc LABELS localization)
add_dependencies(test_localize rosa)
# The CLI under test, by its real path (independent of the test's environment).
target_compile_definitions(test_localize PRIVATE ROSA_CLI_PATH="$<TARGET_FILE:rosa>")
rosa_test(NAME capture_options SOURCES capture_options_test.cpp LINK rosa::stereo rosa::scene
          LABELS localization)
