# The rover daemon's mobility module (picked up by apps/rosad with if(TARGET ...)).
rosa_library(NAME rosad_mobility
  SOURCES src/mobility_module.cpp src/config.cpp
  PUBLIC rosa::mobility rosa::hub rosa::core
  PRIVATE spdlog::spdlog)
# The rosad module interface is a header of libs/rosad.
target_include_directories(rosa_rosad_mobility PUBLIC ${PROJECT_SOURCE_DIR}/libs/rosad/include)
add_subdirectory(ground_station_control)
