add_library(rosa_cli_rover STATIC register.cpp)
add_library(rosa::cli_rover ALIAS rosa_cli_rover)
target_link_libraries(rosa_cli_rover PUBLIC rosa::cli_common
                      PRIVATE rosa::mobility_client rosa::hub rosa::project_options)
