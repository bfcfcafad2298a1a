if(ROSA_BUILD_TESTS)
  include(GoogleTest)
endif()

# rosa_test(NAME ptu_driver SOURCES ... LINK ... [LABELS ...] [TIMEOUT s]): a GoogleTest
# executable whose tests ctest lists one by one. GUI tests run with the offscreen platform.
# Nothing without ROSA_BUILD_TESTS; without the GUI (or Qt) a test of it is left out.
function(rosa_test)
  cmake_parse_arguments(ARG "GUI" "NAME;TIMEOUT" "SOURCES;LINK;LABELS" ${ARGN})
  if(NOT ROSA_BUILD_TESTS OR (ARG_GUI AND NOT ROSA_BUILD_GUI))
    return()
  endif()
  if(NOT ROSA_BUILD_QT)
    get_property(left_out GLOBAL PROPERTY ROSA_LEFT_OUT)
    foreach(dependency IN LISTS ARG_LINK)
      if(dependency MATCHES "^Qt5::" OR dependency IN_LIST left_out)
        return()
      endif()
    endforeach()
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(test_${ARG_NAME} ${ARG_SOURCES})
  if(ARG_GUI)
    # A QApplication exists for the whole run (tests/support/gui_test_main.cpp).
    set(main_lib rosa::gui_test_main)
  else()
    set(main_lib GTest::gtest_main)
  endif()
  target_link_libraries(test_${ARG_NAME} PRIVATE ${ARG_LINK} GTest::gtest GTest::gmock
                        ${main_lib} rosa::test_support rosa::project_options)
  # gtest_discover_tests splits every list value into separate properties, so a second
  # label would swallow the properties after it: the labels go on the folder instead
  # (ctest gives a directory's LABELS to each of its tests), and each property here is one
  # value. The source and build trees are compiled into rosa::test_support.
  if(ARG_LABELS)
    set_property(DIRECTORY APPEND PROPERTY LABELS ${ARG_LABELS})
  endif()
  gtest_discover_tests(test_${ARG_NAME}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} ENVIRONMENT QT_QPA_PLATFORM=offscreen)
endfunction()
