# ROSA Vision (thesis Figure 43): a window over rosa::rosa_vision_control.
if(NOT ROSA_BUILD_GUI)
  return()
endif()
add_library(rosa_vision_window STATIC vision_window.cpp vision_window.h)
target_include_directories(rosa_vision_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rosa_vision_window PUBLIC rosa::rosa_vision_control rosa_app_widgets Qt5::Widgets
                      PRIVATE rosa::project_options)
set_target_properties(rosa_vision_window PROPERTIES AUTOMOC ON)

add_executable(rosa_vision main.cpp)
target_link_libraries(rosa_vision PRIVATE rosa_vision_window rosa::project_options)
rosa_install_program(rosa_vision COMPONENT ground)
