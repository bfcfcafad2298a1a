# Warnings and sanitizers for the suite's own targets.
add_library(rosa_project_options INTERFACE)
add_library(rosa::project_options ALIAS rosa_project_options)
target_compile_options(rosa_project_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)
if(ROSA_WARNINGS_AS_ERRORS)
  target_compile_options(rosa_project_options INTERFACE -Werror)
endif()

if(ROSA_SANITIZE)
  message(STATUS "rosa: sanitizers ${ROSA_SANITIZE}")
  add_compile_options(-fsanitize=${ROSA_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${ROSA_SANITIZE})
endif()

# rosa_library(NAME core SOURCES ... LINK ...): libs/<name> with include/ as its public
# include path, the alias rosa::<name>, and the project's warnings.
function(rosa_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(rosa_${ARG_NAME} STATIC ${ARG_SOURCES})
  add_library(rosa::${ARG_NAME} ALIAS rosa_${ARG_NAME})
  target_include_directories(rosa_${ARG_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(rosa_${ARG_NAME} PUBLIC ${ARG_PUBLIC}
                        PRIVATE ${ARG_PRIVATE} rosa::project_options)
  set_target_properties(rosa_${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
