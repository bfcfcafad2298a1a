# The LED Tracker's logic (thesis 5.3, Figure 54) as a QtCore object: cameras, PTU, marker
# board, the tracking loop on a worker thread, fixes and export. apps/led_tracker is its view.
rosa_library(NAME led_tracker_control
  SOURCES src/controller.cpp include/rosa/led_tracker_control/controller.h
  PUBLIC rosa::mission rosa::tracking rosa::camera rosa::calib rosa::ptu_control
         rosa::marker_control Qt5::Core
  PRIVATE rosa::scene rosa::hub spdlog::spdlog)
set_target_properties(rosa_led_tracker_control PROPERTIES AUTOMOC ON)
