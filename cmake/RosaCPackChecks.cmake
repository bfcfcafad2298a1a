# Read by cpack (CPACK_PROJECT_CONFIG_FILE): the unit and the maintainer scripts carry the
# paths of the build's install prefix, so the packages must be built with that prefix.
if(NOT CPACK_ROSA_INSTALL_PREFIX STREQUAL CPACK_PACKAGING_INSTALL_PREFIX)
  message(FATAL_ERROR "rosa: the Debian packages need a build configured with "
          "-DCMAKE_INSTALL_PREFIX=${CPACK_PACKAGING_INSTALL_PREFIX} (this one has "
          "${CPACK_ROSA_INSTALL_PREFIX}); scripts/check-packages.sh does that")
endif()
