cmake_minimum_required(VERSION 3.22)
project(rpk VERSION 0.1.0 LANGUAGES CXX)

# rpk: the robot perception kit. One target per module, rpk::rpk umbrella.
# Module DAG (enforced by target_link_libraries): see ../shared/DESIGN.md.

option(RPK_BUILD_TESTS  "Build the GoogleTest suites"                         ON)
option(RPK_BUILD_BENCH  "Build the Google Benchmark kernels and drivers"      OFF)
option(RPK_BUILD_PYTHON "Build the Python module"                             OFF)
option(RPK_WITH_PEERS   "Build benchmark peers that link PCL / OpenCV"        OFF)
option(RPK_WERROR       "Treat compiler warnings as errors (on in CI)"        OFF)
option(RPK_ASAN         "Build with AddressSanitizer and UBSan"               OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(RPK_CCACHE ccache)
if(RPK_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RPK_CCACHE})
endif()

include(GNUInstallDirs)
include(cmake/rpk_module.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nanoflann REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Modules in DAG order; each src/<m>/CMakeLists.txt defines rpk_<m> and the alias rpk::<m>.
set(RPK_MODULES core io search features eval registration scan2d segmentation surface sim recognition fusion slam viz)
set(RPK_PRESENT_MODULES)
foreach(m IN LISTS RPK_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
    if(TARGET rpk_${m})
      list(APPEND RPK_PRESENT_MODULES ${m})
    endif()
  endif()
endforeach()

add_library(rpk_rpk INTERFACE)
add_library(rpk::rpk ALIAS rpk_rpk)
set_target_properties(rpk_rpk PROPERTIES EXPORT_NAME rpk)
foreach(m IN LISTS RPK_PRESENT_MODULES)
  if(NOT m STREQUAL "viz")
    target_link_libraries(rpk_rpk INTERFACE rpk_${m})
  endif()
endforeach()

add_subdirectory(apps/rpk)

if(RPK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(RPK_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Install: headers, libraries, the CLI, and an rpkConfig.cmake for find_package(rpk).
install(DIRECTORY include/rpk DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS rpk_rpk EXPORT rpkTargets)
install(EXPORT rpkTargets NAMESPACE rpk:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rpk)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/rpkConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/rpkConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rpk)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rpkConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rpkConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rpkConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rpk)
