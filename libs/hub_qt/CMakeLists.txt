rosa_library(NAME hub_qt
  SOURCES src/qt_client.cpp include/rosa/hub_qt/qt_client.h
  PUBLIC rosa::hub Qt5::Core)
set_target_properties(rosa_hub_qt PROPERTIES AUTOMOC ON)
