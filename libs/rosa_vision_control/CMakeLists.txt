# ROSA Vision: the image store (no Qt; the CLI uses it too) and the window's controller
# (QtCore only).
rosa_library(NAME vision_store
  SOURCES src/image_store.cpp
  PUBLIC rosa::core)
rosa_library(NAME vision_control
  SOURCES src/controller.cpp include/rosa/rosa_vision/controller.h
  PUBLIC rosa::vision_store rosa::camera_protocol rosa::hub rosa::core Qt5::Core
  PRIVATE rosa::hub_qt)
set_target_properties(rosa_vision_control PROPERTIES AUTOMOC ON)
