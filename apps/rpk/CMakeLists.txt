# The rpk CLI: main.cpp + one file per verb under commands/ (each registers itself).
add_executable(rpk
  main.cpp
  progress_bar.cpp
  json_output.cpp
  cli_arguments.cpp
)
target_include_directories(rpk PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rpk PRIVATE rpk::rpk CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET rpk_viz)
  target_link_libraries(rpk PRIVATE rpk_viz)
endif()
rpk_set_warnings(rpk)
install(TARGETS rpk RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Each command file is listed here (explicit sources, DESIGN rule 13).
include(${CMAKE_CURRENT_SOURCE_DIR}/commands/commands.cmake)
