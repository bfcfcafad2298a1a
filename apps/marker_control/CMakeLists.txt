# Marker Control (thesis Figures 27, 36): a window over rosa::marker_control.
if(NOT ROSA_BUILD_GUI)
  return()
endif()
add_library(rosa_marker_window STATIC marker_window.cpp marker_window.h)
target_include_directories(rosa_marker_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rosa_marker_window PUBLIC rosa::marker_control rosa_app_widgets Qt5::Widgets
                      PRIVATE rosa::serial rosa::project_options)
set_target_properties(rosa_marker_window PROPERTIES AUTOMOC ON)

add_executable(marker_control main.cpp)
target_link_libraries(marker_control PRIVATE rosa_marker_window rosa::project_options)
rosa_install_program(marker_control COMPONENT ground)
