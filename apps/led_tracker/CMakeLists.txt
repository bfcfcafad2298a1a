# The LED Tracker (thesis 5.3, Figure 54): a thin window over rosa::led_tracker_control.
if(NOT ROSA_BUILD_GUI)
  return()
endif()
add_executable(led_tracker main.cpp main_window.cpp main_window.h views.cpp views.h)
target_link_libraries(led_tracker PRIVATE rosa::led_tracker_control rosa::ptu_widgets
                      rosa_app_widgets Qt5::Widgets rosa::project_options)
set_target_properties(led_tracker PROPERTIES AUTOMOC ON)
rosa_install_program(led_tracker COMPONENT ground)
