# `rosa`: one command line, one folder per group of subcommands. Each group is a static
# library with a register function that main.cpp calls.
add_subdirectory(common)
set(groups ptu vision hub marker rover tracking camera calibrate)
foreach(group IN LISTS groups)
  add_subdirectory(${group})
endforeach()

add_executable(rosa main.cpp)
target_link_libraries(rosa PRIVATE rosa::cli_common rosa::project_options)
foreach(group IN LISTS groups)
  target_link_libraries(rosa PRIVATE rosa::cli_${group})
endforeach()
rosa_install_program(rosa COMPONENT ground)
