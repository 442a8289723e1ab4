cmake_minimum_required(VERSION 3.20)
project(geotrace VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GEOTRACE_WERROR "Treat warnings in geotrace's own code as errors" OFF)
option(GEOTRACE_BUILD_TESTS "Build the doctest suite" ON)
set(GEOTRACE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
option(GEOTRACE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments every target)" OFF)

find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings for our own targets only (third-party headers are included as SYSTEM by their packages).
# Options structs rely on default member initialisers and are filled with designated
# initialisers that name only what differs, which GCC 12's -Wmissing-field-initializers flags.
add_library(geotrace_warnings INTERFACE)
target_compile_options(geotrace_warnings INTERFACE -Wall -Wextra -Wshadow -pedantic -Wno-missing-field-initializers
                       $<$<BOOL:${GEOTRACE_WERROR}>:-Werror>)
if(GEOTRACE_SANITIZE)
  target_compile_options(geotrace_warnings INTERFACE -fsanitize=${GEOTRACE_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(geotrace_warnings INTERFACE -fsanitize=${GEOTRACE_SANITIZE})
endif()

# Where tests and benchmarks find the shared data (../shared/data/meshes beside the checkout).
set(GEOTRACE_SHARED_MESHES "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/meshes" CACHE PATH
    "Folder of the shared test meshes")

add_subdirectory(mesh)
add_subdirectory(accel)
add_subdirectory(engine)
# bench/ also holds the ground-truth library the tests use.
add_subdirectory(bench)
if(GEOTRACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOTRACE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Install: headers, libraries, the program and a CMake package, so that another project can
# find_package(geotrace) and link geotrace::geotrace.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS geotrace_mesh geotrace_accel geotrace_engine geotrace_lib geotrace_warnings
        EXPORT geotraceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS geotrace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY mesh/include/ accel/include/ engine/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT geotraceTargets NAMESPACE geotrace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geotrace)
configure_package_config_file(cmake/geotraceConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/geotraceConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geotrace)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geotraceConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geotraceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/geotraceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geotrace)
