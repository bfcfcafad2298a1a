add_library(rosa_cli_common STATIC src/command.cpp)
add_library(rosa::cli_common ALIAS rosa_cli_common)
target_include_directories(rosa_cli_common PUBLIC include)
target_link_libraries(rosa_cli_common PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json rosa::core
                      PRIVATE rosa::project_options)
