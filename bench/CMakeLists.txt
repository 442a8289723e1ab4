add_executable(bench_surface bench_surface.cpp)
target_link_libraries(bench_surface PRIVATE geotrace_engine geotrace_testing nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_surface PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_normals bench_normals.cpp)
target_link_libraries(bench_normals PRIVATE geotrace_engine geotrace_testing nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_normals PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_batch bench_batch.cpp)
target_link_libraries(bench_batch PRIVATE geotrace_engine geotrace_formats geotrace_testing nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_batch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Batch exponential maps (issue 24): accuracy, convergence, speed, locality, memory.
add_executable(bench_expmap bench_expmap.cpp)
target_link_libraries(bench_expmap PRIVATE geotrace_engine geotrace_formats geotrace_testing nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_expmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_paper bench_paper.cpp)
target_link_libraries(bench_paper PRIVATE geotrace_engine geotrace_testing nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_paper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Preprocessing (issue 13): `geotrace info` on a 1M-face torus OBJ, end to end and phase by phase.
add_executable(bench_preprocess bench_preprocess.cpp)
target_link_libraries(bench_preprocess PRIVATE geotrace_engine nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_preprocess PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_speed bench_speed.cpp)
target_link_libraries(bench_speed PRIVATE geotrace_engine geotrace_warnings)
set_target_properties(bench_speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE geotrace_engine geotrace_render geotrace_warnings)
set_target_properties(bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Robustness at scale (issue 8): random traces on every mesh, every path checked (check_path,
# engine/check.h). Its quick run is a ctest, below.
add_executable(bench_robust bench_robust.cpp)
target_link_libraries(bench_robust PRIVATE geotrace_engine geotrace_testing nlohmann_json::nlohmann_json geotrace_warnings)
set_target_properties(bench_robust PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(torus_reference torus_reference.cpp)
target_link_libraries(torus_reference PRIVATE geotrace_engine geotrace_testing geotrace_formats geotrace_warnings)
set_target_properties(torus_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The benchmarks' ctest tests, registered whenever the benchmarks are built (tests/ never builds
# them). Both read the shared mesh folder: without it they print one line saying why and exit 77,
# which ctest counts as a skip; with GEOTRACE_REQUIRE_SHARED=1 set that is a failure instead.
#
# bench_robust's quick run (issue 8): random traces on every mesh, both methods, every path
# checked; fails on any failure of any kind. Fewer traces under sanitizers (~10x slower).
if(GEOTRACE_SANITIZE)
  set(robust_quick_traces 40)
else()
  set(robust_quick_traces 150)
endif()
add_test(NAME bench_robust_quick COMMAND bench_robust --quick --traces ${robust_quick_traces})
set_tests_properties(bench_robust_quick PROPERTIES LABELS robust TIMEOUT 900 SKIP_RETURN_CODE 77)

# bench_batch's output smoke run: 600 paths written as csv, json and npy on 1 and 2 threads (a
# few seconds); fails when the two thread counts wrote different bytes. Its numbers are never checked.
add_test(NAME bench_batch_output_smoke COMMAND bench_batch --output ${CMAKE_CURRENT_BINARY_DIR}/output_smoke.json --quick)
set_tests_properties(bench_batch_output_smoke PROPERTIES LABELS bench TIMEOUT 300)

# bench_expmap's smoke run: every part on small meshes (a few seconds); checks only that it runs
# and writes its JSON. The full run is `build/bench_expmap --geotrace build/geotrace`.
add_test(NAME bench_expmap_smoke
         COMMAND bench_expmap --quick --geotrace $<TARGET_FILE:geotrace> --out ${CMAKE_CURRENT_BINARY_DIR}/expmap_smoke.json)
set_tests_properties(bench_expmap_smoke PROPERTIES LABELS bench TIMEOUT 300)

# bench_paper's smoke run: --quick writes every result file as valid JSON with the keys the
# summary reads and finite numbers, and bench/summarize.py turns them into Markdown and plot
# tables (bench/smoke_test.py). The full benchmark is bench/run; its numbers are never checked.
# bench_preprocess's smoke run: a 15,842-face torus, one run of each phase and of `geotrace info`
# (about a second); checks only that it runs and writes its JSON.
add_test(NAME bench_preprocess_smoke
         COMMAND bench_preprocess --quick --geotrace $<TARGET_FILE:geotrace> --out ${CMAKE_CURRENT_BINARY_DIR}/preprocess_smoke.json
                 --dir ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(bench_preprocess_smoke PROPERTIES LABELS bench TIMEOUT 120)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME bench_paper_smoke COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.py $<TARGET_FILE:bench_paper>)
  set_tests_properties(bench_paper_smoke PROPERTIES LABELS bench TIMEOUT 600 SKIP_RETURN_CODE 77)
else()
  message(STATUS "python3 not found: bench_paper_smoke is not registered (bench/summarize.py needs it too)")
endif()
