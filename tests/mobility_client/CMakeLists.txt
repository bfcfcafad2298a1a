# rosa::mobility_client against a real hub and rosad's mobility module (--sim tracks).
rosa_test(NAME mobility_client
  SOURCES mobility_client_test.cpp
  LINK rosa::mobility_client rosa::rosad_mobility
  LABELS mobility)
if(TARGET test_mobility_client)
  # The in-process daemon loop the module's own tests use.
  target_include_directories(test_mobility_client PRIVATE
                             ${PROJECT_SOURCE_DIR}/tests/rosad_mobility)
endif()
