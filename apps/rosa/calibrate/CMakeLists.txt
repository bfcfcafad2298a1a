add_library(rosa_cli_calibrate STATIC register.cpp)
add_library(rosa::cli_calibrate ALIAS rosa_cli_calibrate)
target_link_libraries(rosa_cli_calibrate PUBLIC rosa::cli_common
                      PRIVATE rosa::calibrate rosa::scene rosa::core opencv_imgcodecs
                              rosa::camera rosa::ptu rosa::project_options)
