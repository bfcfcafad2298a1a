# rosad, the rover daemon: a thin program over rosa::rosad (libs/rosad).
add_executable(rosad main.cpp)
target_link_libraries(rosad PRIVATE rosa::rosad rosa::hub CLI11::CLI11 spdlog::spdlog
                      rosa::project_options)
# The mobility module (libs/rosad_mobility) joins when it is part of the build.
if(TARGET rosa_rosad_mobility)
  target_link_libraries(rosad PRIVATE rosa_rosad_mobility)
  target_compile_definitions(rosad PRIVATE ROSAD_WITH_MOBILITY)
endif()
# The camera module (libs/rosad_camera) likewise.
if(TARGET rosa_rosad_camera)
  target_link_libraries(rosad PRIVATE rosa_rosad_camera)
  target_compile_definitions(rosad PRIVATE ROSAD_WITH_CAMERA)
endif()
