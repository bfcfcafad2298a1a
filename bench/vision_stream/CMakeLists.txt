# bench_vision_stream: the rover camera end to end through the hub while the Ground
# Station's commands go the same way (docs/camera-protocol.md, "Figures").
if(NOT ROSA_BUILD_BENCH)
  return()
endif()
add_executable(bench_vision_stream vision_stream.cpp)
target_link_libraries(bench_vision_stream PRIVATE rosa::rosad_camera rosa::rosad rosa::rosad_mobility
                      rosa::hub rosa::scene opencv_core opencv_imgcodecs CLI11::CLI11
                      rosa::project_options)
