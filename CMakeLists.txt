cmake_minimum_required(VERSION 3.22)
project(fluentgrasp VERSION 0.1.0 LANGUAGES CXX)

# Executables land in build/bin, libraries in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(FG_BUILD_TESTS "Build the unit and integration tests" ON)
option(FG_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Where the models and test data live, compiled into the libraries that look them up.
set(FG_MODELS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/models)
set(FG_TESTS_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/tests/data)
set(FG_SHARED_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared/data)
if(NOT EXISTS ${FG_SHARED_DATA_DIR}/milk_cartoon_all_small_clorox.pcd)
  message(WARNING "The real sensor data the tests read is not at ${FG_SHARED_DATA_DIR} (the workplace's "
                  "shared/ folder beside this checkout): the Kinect-scene tests will fail. The demo does not need it.")
endif()

add_compile_options(-Wall -Wextra -Wno-deprecated-declarations)

add_subdirectory(models)
add_subdirectory(perception)
add_subdirectory(idl)
add_subdirectory(service)
add_subdirectory(client)

if(FG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(FG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Exported targets: find_package(fluentgrasp) from an install tree.
include(CMakePackageConfigHelpers)
install(EXPORT fluentgraspTargets NAMESPACE fg:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fluentgrasp)
configure_package_config_file(cmake/fluentgraspConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/fluentgraspConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fluentgrasp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fluentgraspConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fluentgraspConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/fluentgraspConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fluentgrasp)
