# Mobility: kinematics, drive modes, odometry, the track-drive seam (simulation and
# SocketCAN), and the engine that runs them with the safety rules. No Qt, no hub. The
# messages and payload types are rosa::mobility_protocol's.
rosa_library(NAME mobility
  SOURCES src/kinematics.cpp src/odometry.cpp src/drive_modes.cpp src/engine.cpp
          src/simulated_track_drive.cpp src/can_frames.cpp src/socketcan_track_drive.cpp
          src/protocol.cpp
  PUBLIC rosa::mobility_protocol rosa::core nlohmann_json::nlohmann_json)
