if(ROSA_BUILD_BENCH)
  add_executable(vision_bench vision_bench.cpp)
  target_link_libraries(vision_bench PRIVATE rosa::stereo rosa::scene benchmark::benchmark
                        opencv_calib3d opencv_imgproc rosa::project_options)
  target_compile_definitions(vision_bench PRIVATE ROSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
