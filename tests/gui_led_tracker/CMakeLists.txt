rosa_test(NAME gui_led_tracker GUI SOURCES led_tracker_test.cpp window_test.cpp
  LINK rosa::led_tracker_control led_tracker_window rosa::scene rosa::ptu Qt5::Test
  LABELS tracking gui TIMEOUT 180)
# The window test starts the program itself (outside the repository).
if(TARGET test_gui_led_tracker AND TARGET led_tracker)
  add_dependencies(test_gui_led_tracker led_tracker)
endif()
