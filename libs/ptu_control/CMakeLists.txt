# PTU Control's logic as a QtCore object (no widgets), for the PTU Control window, the LED
# Tracker and their tests (README.md).
rosa_library(NAME ptu_control
  SOURCES src/ptu_controller.cpp include/rosa/ptu_control/ptu_controller.h
  PUBLIC rosa::ptu Qt5::Core)
if(TARGET rosa_ptu_control)
  set_target_properties(rosa_ptu_control PROPERTIES AUTOMOC ON)
endif()
