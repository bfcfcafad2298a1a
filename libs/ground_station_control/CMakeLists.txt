# The Ground Station's controller (QtCore), the view model apps/ground_station shows. The
# rover protocol is rosa::mobility_client's; this library adds the operator's view of it.
rosa_library(NAME ground_station_control
  SOURCES src/controller.cpp include/rosa/ground_station_control/controller.h
  PUBLIC rosa::mobility_client rosa::mobility_protocol rosa::hub rosa::hub_qt Qt5::Core)
if(TARGET rosa_ground_station_control)
  set_target_properties(rosa_ground_station_control PROPERTIES AUTOMOC ON)
endif()
