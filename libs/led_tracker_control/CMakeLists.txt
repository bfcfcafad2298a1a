# The LED Tracker's logic (thesis 5.3, Figure 54) as a QtCore object: cameras, PTU, marker
# board, the tracking loop on a worker thread, fixes and export. apps/led_tracker is its view.
rosa_library(NAME led_tracker_control
  SOURCES src/controller.cpp src/recorded_run.cpp src/recorded_run.h
          include/rosa/led_tracker_control/controller.h
  PUBLIC rosa::mission rosa::tracking rosa::camera rosa::calib rosa::ptu_control
         rosa::marker_control Qt5::Core
  PRIVATE rosa::scene rosa::hub spdlog::spdlog)
set_target_properties(rosa_led_tracker_control PROPERTIES AUTOMOC ON)
# Where the default calibration is looked for (defaultCalibrationCandidates): the install
# prefix's data dir seen from the programs' dir (apps/led_tracker installs it there), and
# this source tree's data/ for a build tree.
include(GNUInstallDirs)
file(RELATIVE_PATH led_tracker_bin_to_data "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}"
     "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}")
target_compile_definitions(rosa_led_tracker_control PRIVATE
  ROSA_LED_TRACKER_BIN_TO_DATA="${led_tracker_bin_to_data}"
  ROSA_LED_TRACKER_SOURCE_DATA="${PROJECT_SOURCE_DIR}/data")
