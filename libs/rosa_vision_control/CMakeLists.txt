# ROSA Vision's logic (QtCore only): the window in apps/rosa_vision is a view over it.
rosa_library(NAME rosa_vision_control
  SOURCES src/controller.cpp include/rosa/rosa_vision_control/controller.h
  PUBLIC rosa::camera_client rosa::hub rosa::core Qt5::Core
  PRIVATE rosa::hub_qt)
set_target_properties(rosa_rosa_vision_control PROPERTIES AUTOMOC ON)
