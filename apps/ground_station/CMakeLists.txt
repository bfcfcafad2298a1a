# Ground Station: the window (a view over rosa::ground_station_control's Controller).
if(NOT ROSA_BUILD_GUI)
  return()
endif()
add_library(rosa_ground_station_ui STATIC main_window.cpp main_window.h dialogs.cpp dialogs.h
            map_widget.cpp map_widget.h options.cpp options.h)
add_library(rosa::ground_station_ui ALIAS rosa_ground_station_ui)
target_include_directories(rosa_ground_station_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rosa_ground_station_ui PUBLIC rosa::ground_station_control rosa_app_widgets
                      Qt5::Widgets
                      PRIVATE rosa::project_options)
set_target_properties(rosa_ground_station_ui PROPERTIES AUTOMOC ON)

add_executable(ground_station main.cpp)
target_link_libraries(ground_station PRIVATE rosa::ground_station_ui rosa::project_options)
rosa_install_program(ground_station COMPONENT ground)
