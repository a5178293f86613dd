# rpk_add_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Defines the library rpk_<name>, its alias rpk::<name>, warnings, and install rules.
function(rpk_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rpk_${name} ${ARG_SOURCES})
  add_library(rpk::${name} ALIAS rpk_${name})
  set_target_properties(rpk_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME rpk_${name})
  target_include_directories(rpk_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(rpk_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  rpk_set_warnings(rpk_${name})
  install(TARGETS rpk_${name} EXPORT rpkTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

function(rpk_set_warnings target)
  # -Wno-restrict: GCC 12 false positive on std::string appends at -O2 (GCC PR 105329).
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-restrict)
  if(RPK_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(RPK_ASAN)
    target_compile_options(${target} PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# rpk_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, discovered by ctest.
function(rpk_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} rpk_testing GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  rpk_set_warnings(${name})
  # Data and binary folders are compiled into rpk_testing (tests/CMakeLists.txt); env vars override.
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()
