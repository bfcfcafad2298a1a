# bench_hub: the hub against a ZeroMQ XPUB/XSUB proxy and nats-server (docs/hub-benchmark.md).
if(NOT ROSA_BUILD_BENCH)
  return()
endif()
add_executable(bench_hub bench_hub.cpp)
target_link_libraries(bench_hub PRIVATE rosa::hub PkgConfig::LIBZMQ opencv_core opencv_imgproc
                      opencv_imgcodecs CLI11::CLI11 spdlog::spdlog rosa::project_options)
# The hub is measured as deployed: the rosa-hub program, run as a child.
add_dependencies(bench_hub rosa-hub)
target_compile_definitions(bench_hub PRIVATE ROSA_HUB_PROGRAM="$<TARGET_FILE:rosa-hub>")
