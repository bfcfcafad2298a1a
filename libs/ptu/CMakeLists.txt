# The PTU-46: protocol table, driver over a ByteStream, and the wire-faithful simulator.
# PTU Control's QtCore controller is libs/ptu_control.
rosa_library(NAME ptu
  SOURCES src/protocol.cpp src/driver.cpp src/simulator.cpp
  PUBLIC rosa::serial rosa::core)
