rosa_test(NAME gui_led_tracker GUI SOURCES led_tracker_test.cpp
  LINK rosa::led_tracker_control Qt5::Test LABELS tracking gui TIMEOUT 120)
