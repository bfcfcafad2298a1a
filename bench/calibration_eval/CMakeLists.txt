if(ROSA_BUILD_BENCH)
  add_executable(calibration_eval main.cpp)
  target_link_libraries(calibration_eval PRIVATE rosa::calibrate rosa::scene rosa::stereo opencv_imgcodecs
                        CLI11::CLI11 rosa::project_options)
endif()
