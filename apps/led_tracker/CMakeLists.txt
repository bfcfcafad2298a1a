# The LED Tracker (thesis 5.3, Figure 54): a thin window over rosa::led_tracker_control.
if(NOT ROSA_BUILD_GUI)
  return()
endif()
# The window without main(), for the widget tests (tests/gui_led_tracker).
add_library(led_tracker_window STATIC main_window.cpp main_window.h views.cpp views.h)
target_include_directories(led_tracker_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(led_tracker_window PUBLIC rosa::led_tracker_control rosa::ptu_widgets
                      rosa_app_widgets Qt5::Widgets PRIVATE rosa::project_options)
set_target_properties(led_tracker_window PROPERTIES AUTOMOC ON)
add_executable(led_tracker main.cpp)
target_link_libraries(led_tracker PRIVATE led_tracker_window rosa::project_options)
rosa_install_program(led_tracker COMPONENT ground)
# The default calibration, where the program looks for it first (<prefix>/share/rosa/calib).
include(GNUInstallDirs)
install(FILES ${PROJECT_SOURCE_DIR}/data/calib/thesis-lander.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/rosa/calib COMPONENT ground)
