rosa_test(NAME hub_codec SOURCES codec_test.cpp LINK rosa::hub LABELS hub)
rosa_test(NAME hub_server SOURCES server_test.cpp LINK rosa::hub LABELS hub TIMEOUT 60)
rosa_test(NAME hub_limits SOURCES limits_test.cpp LINK rosa::hub LABELS hub TIMEOUT 60)
rosa_test(NAME hub_core SOURCES routing_core_test.cpp LINK rosa::hub LABELS hub)
rosa_test(NAME hub_qt SOURCES qt_client_test.cpp LINK rosa::hub_qt LABELS hub)
rosa_test(NAME hub_cli SOURCES cli_test.cpp LINK rosa::hub nlohmann_json::nlohmann_json LABELS hub)
add_dependencies(test_hub_cli rosa)
# The program's path, known at build time (not from the environment).
target_compile_definitions(test_hub_cli PRIVATE ROSA_PROGRAM="$<TARGET_FILE:rosa>")
# The stand-alone hub program too (its flags are checked before it listens).
add_dependencies(test_hub_cli rosa-hub)
target_compile_definitions(test_hub_cli PRIVATE ROSA_HUB_PROGRAM="$<TARGET_FILE:rosa-hub>")
