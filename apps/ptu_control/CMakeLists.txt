# PTU Control (thesis Figure 17): a thin window over rosa::ptu_control. The panel is a
# static library of its own, because the LED Tracker embeds it.
if(NOT ROSA_BUILD_GUI)
  return()
endif()

add_library(rosa_ptu_widgets STATIC src/ptu_panel.cpp include/rosa/ptu_widgets/ptu_panel.h)
add_library(rosa::ptu_widgets ALIAS rosa_ptu_widgets)
set_target_properties(rosa_ptu_widgets PROPERTIES AUTOMOC ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(rosa_ptu_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rosa_ptu_widgets PUBLIC rosa::ptu_control rosa_app_widgets Qt5::Widgets
                      PRIVATE rosa::project_options)

add_executable(ptu_control src/main.cpp)
target_link_libraries(ptu_control PRIVATE rosa::ptu_widgets rosa::project_options)
rosa_install_program(ptu_control COMPONENT ground)
