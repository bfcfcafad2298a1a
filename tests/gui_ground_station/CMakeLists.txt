rosa_test(NAME gui_ground_station GUI
  SOURCES ground_station_test.cpp
  LINK rosa::ground_station_ui Qt5::Test rosa::hub
  LABELS mobility gui
  TIMEOUT 120)
if(TARGET test_gui_ground_station)
  target_compile_definitions(test_gui_ground_station PRIVATE
                             ROSA_GS_TEST_BUILD_DIR="${PROJECT_BINARY_DIR}")
endif()
if(TARGET test_gui_ground_station AND TARGET rosad)
  add_dependencies(test_gui_ground_station rosad)
endif()
if(TARGET test_gui_ground_station AND TARGET ground_station)
  add_dependencies(test_gui_ground_station ground_station)  # run under Xvfb by one test
endif()
