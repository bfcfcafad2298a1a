# Byte-stream transport: libserialport for real ports, termios for ptys, pty pairs for the
# simulators, a scripted fake for unit tests, and wire-level fault injection.
rosa_library(NAME serial
  SOURCES src/serial_port.cpp src/fd_stream.cpp src/pty.cpp src/scripted_stream.cpp
          src/faults.cpp
  PUBLIC rosa::core
  PRIVATE PkgConfig::LIBSERIALPORT)
