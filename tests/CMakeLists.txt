find_package(doctest REQUIRED)
include(doctest)

add_executable(geotrace_tests
  main.cpp
  support.cpp
  test_halfedge.cpp
  test_io_obj.cpp
  test_io_ply_off.cpp
  test_normals.cpp
  test_real_meshes.cpp
  test_accel.cpp
  test_cli.cpp
  test_png1.cpp
  test_straightest.cpp
  test_trace.cpp
  test_expmap.cpp
  test_batch.cpp
  test_bench_smoke.cpp
)
target_link_libraries(geotrace_tests PRIVATE geotrace_engine geotrace_verify doctest::doctest geotrace_warnings)
target_compile_definitions(geotrace_tests PRIVATE
  GEOTRACE_SHARED_MESHES="${GEOTRACE_SHARED_MESHES}"
  GEOTRACE_BINARY="$<TARGET_FILE:geotrace>"
  GEOTRACE_BENCH_PAPER="$<TARGET_FILE:bench_paper>")
add_dependencies(geotrace_tests geotrace bench_paper)
doctest_discover_tests(geotrace_tests)

