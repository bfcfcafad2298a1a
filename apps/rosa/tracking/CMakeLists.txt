add_library(rosa_cli_tracking STATIC register.cpp)
add_library(rosa::cli_tracking ALIAS rosa_cli_tracking)
target_link_libraries(rosa_cli_tracking PUBLIC rosa::cli_common
                      PRIVATE rosa::mission rosa::tracking rosa::calib rosa::project_options)
