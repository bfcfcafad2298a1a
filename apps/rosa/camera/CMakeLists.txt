add_library(rosa_cli_camera STATIC register.cpp)
add_library(rosa::cli_camera ALIAS rosa_cli_camera)
target_link_libraries(rosa_cli_camera PUBLIC rosa::cli_common
                      PRIVATE rosa::camera_client rosa::hub rosa::core
                              rosa::project_options)
