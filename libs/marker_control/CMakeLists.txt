# Marker Control's controller (QtCore only, README.md): what the window shows and tests
# drive, over one board link (rosa::marker_client).
rosa_library(NAME marker_control
  SOURCES src/controller.cpp include/rosa/marker_control/controller.h
  PUBLIC rosa::marker_client rosa::marker Qt5::Core)
if(TARGET rosa_marker_control)
  set_target_properties(rosa_marker_control PROPERTIES AUTOMOC ON)
endif()
