# The installed suite works outside the tree: install this build into a temporary root,
# check the layout, then configure, build and run a consumer project against it
# (docs/installing.md). Needs the whole tree built (it installs every component); skipped
# when it is not.
add_test(NAME install_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
          ${PROJECT_BINARY_DIR} ${CMAKE_INSTALL_PREFIX} ${CMAKE_INSTALL_FULL_BINDIR}
          ${PROJECT_VERSION} ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_COMPILER_LAUNCHER}"
          "${ROSA_SANITIZE}" ${PROJECT_SOURCE_DIR}/data/calib/thesis-lander.yaml)
# 77: the tree is only partly built (nothing to install), e.g. the ThreadSanitizer stage's.
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 300 SKIP_RETURN_CODE 77)
