add_library(rosa_cli_vision STATIC register.cpp)
add_library(rosa::cli_vision ALIAS rosa_cli_vision)
target_link_libraries(rosa_cli_vision PUBLIC rosa::cli_common
                      PRIVATE rosa::stereo rosa::scene rosa::project_options)
