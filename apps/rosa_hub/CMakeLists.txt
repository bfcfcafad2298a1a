# rosa-hub: the hub as a small program of its own (rosa::core and rosa::hub; no Qt, no
# OpenCV), and its options and run loop as a library that `rosa hub` shares.
add_library(rosa_hub_program STATIC hub_program.cpp)
add_library(rosa::hub_program ALIAS rosa_hub_program)
target_include_directories(rosa_hub_program PUBLIC include)
target_link_libraries(rosa_hub_program PUBLIC CLI11::CLI11 PRIVATE rosa::core rosa::hub
                      rosa::project_options)
add_executable(rosa-hub main.cpp)
target_link_libraries(rosa-hub PRIVATE rosa::hub_program rosa::project_options)
rosa_install_program(rosa-hub COMPONENT hub)
