# The Ground Station's controller (QtCore), the view model apps/ground_station shows.
rosa_library(NAME ground_station_control
  SOURCES src/controller.cpp include/rosa/ground_station/controller.h
  PUBLIC rosa::mobility rosa::hub rosa::hub_qt Qt5::Core)
set_target_properties(rosa_ground_station_control PROPERTIES AUTOMOC ON)
