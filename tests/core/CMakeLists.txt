rosa_test(NAME core SOURCES clock_test.cpp atomic_file_test.cpp endpoint_test.cpp bounded_file_test.cpp
          LINK rosa::core LABELS core)
