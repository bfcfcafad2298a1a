rosa_test(NAME capture SOURCES capture_test.cpp LINK rosa::capture rosa::core opencv_imgcodecs
          LABELS localization)
