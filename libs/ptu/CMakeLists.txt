# The PTU-46: protocol table, driver over a ByteStream, and the wire-faithful simulator.
rosa_library(NAME ptu
  SOURCES src/protocol.cpp src/driver.cpp src/simulator.cpp
  PUBLIC rosa::serial rosa::core)

# The PTU Control window's logic as a QtCore object (no widgets), for the app and its tests.
add_library(rosa_ptu_control STATIC control/src/ptu_controller.cpp control/include/rosa/ptu/ptu_controller.h)
add_library(rosa::ptu_control ALIAS rosa_ptu_control)
set_target_properties(rosa_ptu_control PROPERTIES AUTOMOC ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(rosa_ptu_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/control/include)
target_link_libraries(rosa_ptu_control PUBLIC rosa::ptu Qt5::Core PRIVATE rosa::project_options)
