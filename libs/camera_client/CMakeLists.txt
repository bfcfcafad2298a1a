# The ground side of the rover camera: its hub commands and publications (CameraClient) and
# where frames are kept (ImageStore). No Qt: ROSA Vision and `rosa vision` both link it.
rosa_library(NAME camera_client
  SOURCES src/camera_client.cpp src/image_store.cpp
  PUBLIC rosa::camera_protocol rosa::hub rosa::core)
