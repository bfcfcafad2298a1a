cmake_minimum_required(VERSION 3.25)
project(rosa VERSION 0.1.0 DESCRIPTION "ROSA ground-station suite" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(CMakeDependentOption)
option(ROSA_BUILD_QT "Build the libraries that use QtCore (the windows' controllers)" ON)
cmake_dependent_option(ROSA_BUILD_GUI "Build the Qt Widgets apps and their tests" ON
                       "ROSA_BUILD_QT" OFF)
option(ROSA_BUILD_BENCH "Build the benchmark and evaluation programs" ON)
option(ROSA_BUILD_TESTS "Build the tests (needs GoogleTest)" ON)
option(ROSA_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(ROSA_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
option(ROSA_CCACHE "Compile through ccache when it is installed" ON)
find_program(ROSA_CCACHE_PROGRAM ccache)
if(ROSA_CCACHE AND ROSA_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # The cache is kept outside the tree (ccache's own default, ~/.cache/ccache), so a fresh
  # clone on a machine that built the suite before starts warm. Paths are made relative to
  # the tree and the build folder is left out of the hash, so every build folder at the
  # same depth and every clone share the cache (docs/testing.md).
  set(CMAKE_CXX_COMPILER_LAUNCHER env CCACHE_BASEDIR=${CMAKE_CURRENT_SOURCE_DIR}
      CCACHE_NOHASHDIR=1 CCACHE_MAXSIZE=12G ${ROSA_CCACHE_PROGRAM})
  message(STATUS "rosa: compiling through ${ROSA_CCACHE_PROGRAM}")
endif()
include(RosaOptions)
include(RosaTesting)

# Third-party packages, all from Debian 12 (scripts/setup.sh installs them).
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(spdlog REQUIRED)
if(ROSA_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(ROSA_BUILD_QT)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Core)
endif()
if(ROSA_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Gui Test Charts)
endif()
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
if(ROSA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  pkg_check_modules(LIBZMQ REQUIRED IMPORTED_TARGET libzmq)
endif()

enable_testing()

# Every folder below libs/, apps/, tests/ and bench/ with a CMakeLists.txt is a component.
# Targets may link components defined later: CMake resolves target names at generate time.
set(areas libs apps)
if(ROSA_BUILD_TESTS)
  list(APPEND areas tests)
endif()
if(ROSA_BUILD_BENCH)
  list(APPEND areas bench)
endif()
foreach(area IN LISTS areas)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${area}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endforeach()

# What `cmake --install` puts beside the programs and libraries (the unit, the udev rule,
# the example configuration, desktop files, docs), the CMake package files, and the
# Debian packages (docs/installing.md).
add_subdirectory(packaging)
include(RosaPackaging)

# The layering of docs/architecture.md, checked now that every target exists.
include(RosaLayers)
rosa_check_layers()
