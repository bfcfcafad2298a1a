add_library(rosa_cli_ptu STATIC register.cpp driver_commands.cpp sim_command.cpp)
add_library(rosa::cli_ptu ALIAS rosa_cli_ptu)
target_link_libraries(rosa_cli_ptu PUBLIC rosa::cli_common PRIVATE rosa::ptu rosa::project_options)
