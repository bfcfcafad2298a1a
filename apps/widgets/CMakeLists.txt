# Widgets the three GUIs share: the connection lamp, stale-value labels and the stop key.
# A small library under apps/, because libs/ never link Qt Widgets.
if(NOT ROSA_BUILD_GUI)
  return()
endif()
add_library(rosa_app_widgets STATIC src/status_widgets.cpp
            include/rosa/app_widgets/status_widgets.h)
add_library(rosa::app_widgets ALIAS rosa_app_widgets)
set_target_properties(rosa_app_widgets PROPERTIES AUTOMOC ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(rosa_app_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rosa_app_widgets PUBLIC rosa::core Qt5::Widgets PRIVATE rosa::project_options)
