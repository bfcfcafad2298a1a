# The ground side's one link to the marker board (README.md): MarkerLink, over a serial port
# (SerialMarkerLink) or through the hub to rosad's marker module (HubMarkerLink). No Qt.
rosa_library(NAME marker_client
  SOURCES src/link.cpp src/hub_link.cpp src/serial_link.cpp
  PUBLIC rosa::marker rosa::hub rosa::core)
