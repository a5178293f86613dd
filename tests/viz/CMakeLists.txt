# rpk::viz tests: GoogleTest suite test_viz, and the headless-Chromium viewer test (viz_viewer_browser).
rpk_add_test(test_viz
  SOURCES test_render.cpp test_plot.cpp test_viewer.cpp
  LIBS rpk_viz rpk_io)

# Browser test of the viewer page: a small C++ program writes the page (fixture), then node drives
# headless Chromium with playwright-core. Exit code 77 = skipped (no chromium or node_modules).
add_executable(make_viewer_test_page make_viewer_test_page.cpp)
target_link_libraries(make_viewer_test_page PRIVATE rpk_viz rpk_testing)
target_include_directories(make_viewer_test_page PRIVATE ${PROJECT_SOURCE_DIR}/tests)
rpk_set_warnings(make_viewer_test_page)
add_dependencies(test_viz make_viewer_test_page)
set(_page ${CMAKE_CURRENT_BINARY_DIR}/viewer_test_page.html)
add_test(NAME viz_viewer_page COMMAND make_viewer_test_page ${_page})
set_tests_properties(viz_viewer_page PROPERTIES FIXTURES_SETUP viz_viewer_page)
find_program(RPK_NODE node)
if(RPK_NODE)
  add_test(NAME viz_viewer_browser COMMAND ${RPK_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/viewer_test.mjs ${_page})
else()
  add_test(NAME viz_viewer_browser COMMAND sh -c "echo 'SKIP: node not found (run scripts/install-deps.sh)'; exit 77")
endif()
set_tests_properties(viz_viewer_browser PROPERTIES FIXTURES_REQUIRED viz_viewer_page SKIP_RETURN_CODE 77 TIMEOUT 60)
