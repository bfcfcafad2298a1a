if(ROSA_BUILD_BENCH)
  add_executable(tracking_eval main.cpp)
  target_link_libraries(tracking_eval PRIVATE rosa::mission rosa::tracking rosa::marker_client rosa::mobility_client
                        rosa::test_support CLI11::CLI11
                        rosa::project_options)
endif()
