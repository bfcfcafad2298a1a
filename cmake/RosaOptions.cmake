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

include(GNUInstallDirs)

# rosa_library(NAME core SOURCES ... PUBLIC ... PRIVATE ... [COMPONENT dev]): libs/<name>
# with include/ as its public include path, the alias rosa::<name>, and the project's
# warnings. It is installed (static library, headers) in the export set rosaTargets, so
# find_package(rosa) gives rosa::<name> outside the tree (cmake/rosaConfig.cmake.in).
# A library that links Qt gets moc (AUTOMOC). Without Qt (ROSA_BUILD_QT=OFF) it is left
# out, and with it those that link it.
function(rosa_library)
  cmake_parse_arguments(ARG "" "NAME;COMPONENT" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  if(NOT ROSA_BUILD_QT)
    get_property(left_out GLOBAL PROPERTY ROSA_LEFT_OUT)
    foreach(dependency IN LISTS ARG_PUBLIC ARG_PRIVATE)
      if(dependency MATCHES "^Qt5::" OR dependency IN_LIST left_out)
        message(STATUS "rosa: rosa::${ARG_NAME} left out (ROSA_BUILD_QT=OFF; it links ${dependency})")
        set_property(GLOBAL APPEND PROPERTY ROSA_LEFT_OUT rosa::${ARG_NAME})
        # A stand-in without the rosa:: alias: the folder's own set_target_properties lines
        # still work, and a target that links rosa::${ARG_NAME} fails to configure.
        add_library(rosa_${ARG_NAME} INTERFACE)
        return()
      endif()
    endforeach()
  endif()
  if(NOT ARG_COMPONENT)
    set(ARG_COMPONENT dev)
  endif()
  add_library(rosa_${ARG_NAME} STATIC ${ARG_SOURCES})
  add_library(rosa::${ARG_NAME} ALIAS rosa_${ARG_NAME})
  set_property(GLOBAL APPEND PROPERTY ROSA_LIBRARIES rosa_${ARG_NAME})
  target_include_directories(rosa_${ARG_NAME}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # The warnings are the suite's own business: an installed library does not pass them on.
  target_link_libraries(rosa_${ARG_NAME} PUBLIC ${ARG_PUBLIC}
                        PRIVATE ${ARG_PRIVATE} $<BUILD_INTERFACE:rosa::project_options>)
  set_target_properties(rosa_${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        EXPORT_NAME ${ARG_NAME})
  if("${ARG_PUBLIC};${ARG_PRIVATE}" MATCHES "Qt5::")
    set_target_properties(rosa_${ARG_NAME} PROPERTIES AUTOMOC ON)
  endif()
  rosa_install_library(rosa_${ARG_NAME} COMPONENT ${ARG_COMPONENT}
                       HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/include)
endfunction()

# rosa_install_library(<target> [COMPONENT dev] [HEADERS <include dir>]): installs a
# library target into the export set and its headers under include/. rosa_library calls
# it; a library made with add_library directly calls it too (its EXPORT_NAME is its name
# after rosa::).
function(rosa_install_library target)
  cmake_parse_arguments(ARG "" "COMPONENT;HEADERS" "" ${ARGN})
  if(NOT ARG_COMPONENT)
    set(ARG_COMPONENT dev)
  endif()
  install(TARGETS ${target} EXPORT rosaTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${ARG_COMPONENT}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${ARG_COMPONENT}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(ARG_HEADERS AND IS_DIRECTORY ${ARG_HEADERS})
    install(DIRECTORY ${ARG_HEADERS}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            COMPONENT ${ARG_COMPONENT} FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
  endif()
endfunction()

# rosa_install_program(<target> COMPONENT rover|hub|ground): a program into bin/, in the
# Debian package of its component (cmake/RosaPackaging.cmake). Its sources see the
# project's version as ROSA_VERSION (for --version).
function(rosa_install_program target)
  cmake_parse_arguments(ARG "" "COMPONENT" "" ${ARGN})
  target_compile_definitions(${target} PRIVATE ROSA_VERSION="${PROJECT_VERSION}")
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${ARG_COMPONENT})
endfunction()
