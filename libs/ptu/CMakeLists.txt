# The PTU-46: protocol table, driver over a ByteStream, and the wire-faithful simulator.
rosa_library(NAME ptu
  SOURCES src/protocol.cpp src/driver.cpp src/simulator.cpp
  PUBLIC rosa::serial rosa::core)
