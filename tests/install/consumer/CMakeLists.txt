# A program outside the tree, built against an installed suite (tests/install): it finds
# rosa with find_package and links two of its libraries by their exported names.
cmake_minimum_required(VERSION 3.25)
project(rosa_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(rosa 0.1 REQUIRED)

add_executable(rosa_consumer main.cpp)
target_link_libraries(rosa_consumer PRIVATE rosa::ptu rosa::stereo)
target_compile_definitions(rosa_consumer PRIVATE ROSA_FOUND_VERSION="${rosa_VERSION}")
