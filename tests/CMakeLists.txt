find_package(doctest REQUIRED)
include(doctest)

add_executable(geotrace_tests
  main.cpp
  support.cpp
  test_halfedge.cpp
  test_io_obj.cpp
  test_io_obj_fast.cpp
  test_io_ply_off.cpp
  test_normals.cpp
  test_normal_fit.cpp
  test_real_meshes.cpp
  test_accel.cpp
  test_cli.cpp
  test_png1.cpp
  test_normal_repair.cpp
  test_straightest.cpp
  test_trace.cpp
  test_expmap.cpp
  test_batch.cpp
  test_render.cpp
  test_bad_input.cpp
  test_api.cpp
  test_fuzz_regressions.cpp
  test_threads.cpp
  test_output.cpp
  test_end_state.cpp
  fuzz/fuzz_entries.cpp
)
target_link_libraries(geotrace_tests PRIVATE geotrace_engine geotrace_formats geotrace_render geotrace_testing
                      nlohmann_json::nlohmann_json doctest::doctest geotrace_warnings)
target_compile_definitions(geotrace_tests PRIVATE
  GEOTRACE_BINARY="$<TARGET_FILE:geotrace>"
  GEOTRACE_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz"
  GEOTRACE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(geotrace_tests geotrace)
# A case that needs the shared mesh folder and finds none prints "SKIPPED: <why>" and returns
# (support.h, skip_without_shared_meshes): ctest counts it as skipped, not passed. A ctest test
# that ran no doctest case fails: a name doctest_discover_tests cannot pass back to doctest (a ';'
# cuts it, and the filter then matches nothing) would otherwise pass without running.
doctest_discover_tests(geotrace_tests PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: "
                       FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")


# geotrace trace under mpirun against one process (tests/mpi/mpi_trace.sh), in a GEOTRACE_MPI
# build: every format byte-identical for 2, 3 and 8 ranks (oversubscribed on CI's 2 cores), bad
# input, a killed rank.
if(GEOTRACE_MPI)
  foreach(np 2 3 8)
    add_test(NAME mpi_trace_same_bytes_np${np}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_trace.sh $<TARGET_FILE:geotrace> same ${np})
  endforeach()
  add_test(NAME mpi_trace_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_trace.sh $<TARGET_FILE:geotrace> errors)
  add_test(NAME mpi_trace_killed_rank COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_trace.sh $<TARGET_FILE:geotrace> killed)
  # docs/mpi.md's code blocks as a user pastes them, this build standing for build-mpi/.
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME docs_blocks_mpi COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/readme_blocks.py
                                        ${PROJECT_SOURCE_DIR}/docs/mpi.md ${PROJECT_BINARY_DIR} --mpi)
  set_tests_properties(mpi_trace_same_bytes_np2 mpi_trace_same_bytes_np3 mpi_trace_same_bytes_np8 mpi_trace_bad_input
                       mpi_trace_killed_rank docs_blocks_mpi PROPERTIES LABELS mpi RUN_SERIAL ON)
endif()
