rosa_test(NAME ptu_protocol SOURCES protocol_test.cpp LINK rosa::ptu LABELS ptu TIMEOUT 30)
rosa_test(NAME ptu_simulator SOURCES simulator_test.cpp LINK rosa::ptu LABELS ptu TIMEOUT 60)
rosa_test(NAME ptu_driver SOURCES driver_test.cpp LINK rosa::ptu LABELS ptu TIMEOUT 60)
rosa_test(NAME ptu_cli SOURCES cli_test.cpp LINK rosa::ptu rosa::serial nlohmann_json::nlohmann_json LABELS ptu
          TIMEOUT 120)
add_dependencies(test_ptu_cli rosa)
