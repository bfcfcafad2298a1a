add_library(rosa_cli_marker STATIC register.cpp)
add_library(rosa::cli_marker ALIAS rosa_cli_marker)
target_link_libraries(rosa_cli_marker PUBLIC rosa::cli_common PRIVATE rosa::marker
                      rosa::project_options)
