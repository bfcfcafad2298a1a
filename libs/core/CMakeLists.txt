rosa_library(NAME core
  SOURCES src/clock.cpp src/atomic_file.cpp src/bounded_file.cpp src/log.cpp src/endpoint.cpp src/led.cpp
  PUBLIC Threads::Threads spdlog::spdlog nlohmann_json::nlohmann_json)
