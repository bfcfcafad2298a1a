add_library(rosa_cli_tracking STATIC register.cpp)
add_library(rosa::cli_tracking ALIAS rosa_cli_tracking)
target_link_libraries(rosa_cli_tracking PUBLIC rosa::cli_common
                      PRIVATE rosa::mission rosa::tracking rosa::calib rosa::project_options)
# The report's plots are drawn with Qt Charts (offscreen); without the GUI parts the report
# has its tables only.
if(ROSA_BUILD_GUI)
  target_sources(rosa_cli_tracking PRIVATE plots.cpp)
  target_compile_definitions(rosa_cli_tracking PRIVATE ROSA_WITH_PLOTS)
  target_link_libraries(rosa_cli_tracking PRIVATE Qt5::Widgets Qt5::Charts)
endif()
