cmake_minimum_required(VERSION 3.20)
project(geotrace VERSION 0.1.0 LANGUAGES CXX)

# Our own targets ask for C++20 through a PUBLIC compile feature (so consumers of the installed
# package get it too); this only sets the default for third-party code compiled here.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GEOTRACE_BUILD_CLI "Build the geotrace program (needs CLI11, nlohmann-json, stb)" ON)
option(GEOTRACE_BUILD_TESTS "Build the doctest suite (needs the program and doctest)" ON)
option(GEOTRACE_BUILD_BENCH "Build the benchmarks (needs nlohmann-json)" ON)
option(GEOTRACE_WERROR "Treat warnings in geotrace's own code as errors" OFF)
set(GEOTRACE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
option(GEOTRACE_MPI "Share geotrace trace's batches among the ranks of an MPI job (needs Open MPI: libopenmpi-dev)" OFF)
option(GEOTRACE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments every target)" OFF)
# The Python module (python/): on by default where pybind11 and numpy are installed.
include(cmake/python.cmake)
if(GEOTRACE_BUILD_TESTS AND NOT GEOTRACE_BUILD_CLI)
  message(FATAL_ERROR "GEOTRACE_BUILD_TESTS needs GEOTRACE_BUILD_CLI (the tests run the program)")
endif()

# The library needs only these two (and tinyobjloader, privately, to read OBJ files).
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
# The front ends' packages.
if(GEOTRACE_BUILD_CLI OR GEOTRACE_BUILD_BENCH OR GEOTRACE_PYTHON)
  find_package(nlohmann_json 3 REQUIRED)
endif()
if(GEOTRACE_BUILD_CLI)
  find_package(CLI11 REQUIRED)
endif()

# Warnings and sanitizers for our own targets only (third-party headers come in as SYSTEM). A
# build-tree-only target linked PRIVATE everywhere: never exported, never seen by consumers.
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

# The library, one room per folder, each depending only on the ones before it.
add_subdirectory(mesh)      # half-edge mesh, readers, normals, generated meshes
add_subdirectory(surface)   # the smooth surface M-hat (PNG1 patches)
add_subdirectory(accel)     # Embree: projection, closest points, rays
add_subdirectory(engine)    # the geodesic library: model, seeds, tracers, batch, expmap, checks
# Front ends, on top of the library.
if(GEOTRACE_BUILD_CLI OR GEOTRACE_BUILD_BENCH OR GEOTRACE_PYTHON)
  add_subdirectory(formats)  # path writers and readers (JSON, CSV, OBJ), info JSON, atomic files
endif()
if(GEOTRACE_BUILD_CLI OR GEOTRACE_BUILD_BENCH)
  add_subdirectory(render)   # pictures: ray-cast shading, tubes, PNG
endif()
if(GEOTRACE_BUILD_CLI)
  add_subdirectory(cli)      # the geotrace program
endif()
if(GEOTRACE_BUILD_TESTS OR GEOTRACE_BUILD_BENCH OR GEOTRACE_FUZZ)
  add_subdirectory(testing)  # ground truth shared by tests and benchmarks
endif()
if(GEOTRACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOTRACE_BUILD_BENCH)
  enable_testing()
  add_subdirectory(bench)
endif()
if(GEOTRACE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GEOTRACE_PYTHON)
  add_subdirectory(python)   # import geotrace: the library from Python, numpy in and out (and its pytest suite)
endif()

include(cmake/install.cmake)
