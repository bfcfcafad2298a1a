# The CMake package files (find_package(rosa)) and the Debian packages (CPack), one per
# install component (docs/installing.md):
#   rover  -> rosa-rover   rosad, its unit, system user, udev rule, configuration; no Qt
#   hub    -> rosa-hub     rosa-hub, the hub a lander runs; no Qt, no OpenCV
#   ground -> rosa-ground  the rosa command line, the Qt windows, their desktop files
#   dev    -> rosa-dev     static libraries, headers, CMake package files
include(CMakePackageConfigHelpers)

set(ROSA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rosa)
install(EXPORT rosaTargets NAMESPACE rosa:: DESTINATION ${ROSA_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/rosaConfig.cmake.in
  ${PROJECT_BINARY_DIR}/rosaConfig.cmake INSTALL_DESTINATION ${ROSA_CMAKE_DIR})
# 0.x: a new minor version may change the libraries' interfaces.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rosaConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rosaConfig.cmake ${PROJECT_BINARY_DIR}/rosaConfigVersion.cmake
        DESTINATION ${ROSA_CMAKE_DIR} COMPONENT dev)

# Debian packages: `cpack -G DEB` in a build configured with -DCMAKE_INSTALL_PREFIX=/usr
# (scripts/check-packages.sh).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rosa)
set(CPACK_PACKAGE_VENDOR "ROSA project")
set(CPACK_PACKAGE_CONTACT "ROSA maintainers <rosa@example.org>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_ROSA_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_LIST_DIR}/RosaCPackChecks.cmake)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
# Without the GUI, rosa-ground is the command line and the docs.
set(CPACK_COMPONENTS_ALL rover hub ground dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Library dependencies from the programs themselves (dpkg-shlibdeps, package dpkg-dev).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

# Each package's description is its component's: a summary line, then the text.
set(CPACK_DEBIAN_ROVER_PACKAGE_NAME rosa-rover)
set(CPACK_COMPONENT_ROVER_DESCRIPTION "ROSA rover daemon (rosad)
rosad runs on the rover's onboard PC: it connects to the lander's hub and hosts the
marker board, mobility and camera modules. Installs and starts the rosad systemd unit
as the system user rosa, a udev rule for the marker board's serial adapter, and the
example configuration /etc/rosa/rosad.json.")
set(rover_scripts ${PROJECT_BINARY_DIR}/packaging/debian/rover)
set(CPACK_DEBIAN_ROVER_PACKAGE_CONTROL_EXTRA ${rover_scripts}/postinst ${rover_scripts}/prerm
    ${rover_scripts}/postrm ${rover_scripts}/conffiles)
# The maintainer scripts create the user with systemd-sysusers, or useradd without systemd.
set(CPACK_DEBIAN_ROVER_PACKAGE_RECOMMENDS systemd)

set(CPACK_DEBIAN_HUB_PACKAGE_NAME rosa-hub)
set(CPACK_COMPONENT_HUB_DESCRIPTION "ROSA hub (rosa-hub)
The GIMnet-like hub a lander runs: modules connect, authenticate with the deployment's
secret, register a name and exchange messages.")

set(CPACK_DEBIAN_GROUND_PACKAGE_NAME rosa-ground)
set(CPACK_COMPONENT_GROUND_DESCRIPTION "ROSA ground station: the rosa command line and the windows
The rosa command line (PTU, simulators, localization, calibration, hub, marker, rover,
missions) and the Qt windows PTU Control, Marker Control, Ground Station, ROSA Vision
and LED Tracker, with their desktop files and the operator guides.")
set(CPACK_DEBIAN_GROUND_PACKAGE_RECOMMENDS rosa-hub)

set(CPACK_DEBIAN_DEV_PACKAGE_NAME rosa-dev)
set(CPACK_COMPONENT_DEV_DESCRIPTION "ROSA suite libraries: static libraries, headers, CMake files
The suite's libraries (protocols, drivers, simulators, localization, tracking) for
programs of your own: find_package(rosa) and link rosa::<name>.")
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
# Static libraries: what they link, as development packages.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "cmake, pkg-config, libeigen3-dev, libopencv-dev, \
nlohmann-json3-dev, libspdlog-dev, libssl-dev, libserialport-dev")
if(ROSA_BUILD_QT)
  string(APPEND CPACK_DEBIAN_DEV_PACKAGE_DEPENDS ", qtbase5-dev")
endif()
include(CPack)
