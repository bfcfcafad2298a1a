add_library(rosa_cli_hub STATIC register.cpp hub_server_command.cpp hubctl_command.cpp)
add_library(rosa::cli_hub ALIAS rosa_cli_hub)
target_link_libraries(rosa_cli_hub PUBLIC rosa::cli_common
                      PRIVATE rosa::hub rosa::hub_program rosa::project_options)
