find_package(OpenSSL REQUIRED COMPONENTS Crypto)
rosa_library(NAME hub
  SOURCES src/protocol.cpp src/socket_util.cpp src/routing_core.cpp src/server.cpp src/client.cpp src/raw_peer.cpp
  PUBLIC rosa::core nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto spdlog::spdlog)
