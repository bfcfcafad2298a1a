# rosad, the rover daemon: a thin program over rosa::rosad (libs/rosad) and exactly the
# modules listed in ROSAD_MODULES, each its own library (libs/rosad_<module>). A module
# left out is still known to rosad: configuring it is an error, not silently ignored.
set(ROSAD_ALL_MODULES marker mobility camera)
set(ROSAD_MODULES "${ROSAD_ALL_MODULES}" CACHE STRING
    "rosad's built-in modules, a ;-list of: marker mobility camera")
add_executable(rosad main.cpp)
target_link_libraries(rosad PRIVATE rosa::rosad rosa::hub CLI11::CLI11 spdlog::spdlog
                      rosa::project_options)
foreach(module IN LISTS ROSAD_MODULES)
  if(NOT module IN_LIST ROSAD_ALL_MODULES)
    message(FATAL_ERROR "ROSAD_MODULES: unknown module '${module}' (known: ${ROSAD_ALL_MODULES})")
  endif()
  string(TOUPPER "${module}" upper)
  target_link_libraries(rosad PRIVATE rosa::rosad_${module})
  target_compile_definitions(rosad PRIVATE ROSAD_WITH_${upper})
endforeach()
rosa_install_program(rosad COMPONENT rover)
