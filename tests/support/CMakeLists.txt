# Helpers shared by the tests: paths, temporary folders, and a main() with a QApplication
# for the GUI tests.
add_library(rosa_test_support STATIC test_support.cpp)
add_library(rosa::test_support ALIAS rosa_test_support)
target_include_directories(rosa_test_support PUBLIC include)
target_link_libraries(rosa_test_support PUBLIC GTest::gtest PRIVATE rosa::project_options)
target_compile_definitions(rosa_test_support PRIVATE ROSA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           ROSA_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")

if(ROSA_BUILD_GUI)
  add_library(rosa_gui_test_main STATIC gui_test_main.cpp)
  add_library(rosa::gui_test_main ALIAS rosa_gui_test_main)
  target_link_libraries(rosa_gui_test_main PUBLIC GTest::gtest Qt5::Widgets Qt5::Test
                        PRIVATE rosa::project_options)
endif()
