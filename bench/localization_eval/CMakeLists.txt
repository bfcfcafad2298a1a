if(ROSA_BUILD_BENCH)
  add_executable(localization_eval main.cpp)
  target_link_libraries(localization_eval PRIVATE rosa::stereo rosa::scene CLI11::CLI11
                        rosa::project_options)
endif()
