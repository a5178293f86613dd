# Test suites mirror the modules. tests/testing/ holds shared helpers (scene makers, data paths).
add_library(rpk_testing STATIC testing/shared_data.cpp testing/scenes.cpp)
target_include_directories(rpk_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rpk_testing PUBLIC rpk_core GTest::gtest)
target_compile_definitions(rpk_testing PRIVATE
  RPK_DEFAULT_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  RPK_DEFAULT_BINARY_DIR="${PROJECT_BINARY_DIR}")

foreach(m IN LISTS RPK_PRESENT_MODULES ITEMS cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
