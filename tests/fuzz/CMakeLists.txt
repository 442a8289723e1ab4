# libFuzzer targets (GEOTRACE_FUZZ=ON, clang only): fuzz_obj, fuzz_ply, fuzz_off, fuzz_trace.
# See README.md here for the smoke run and longer runs.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GEOTRACE_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# Every geotrace target gets coverage instrumentation, ASan and UBSan (UBSan aborting, so that
# libFuzzer sees undefined behaviour as a crash); the fuzz mains add libFuzzer's driver.
set(geotrace_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all)
target_compile_options(geotrace_warnings INTERFACE -fsanitize=fuzzer-no-link ${geotrace_fuzz_sanitizers}
                       -fno-omit-frame-pointer)
target_link_options(geotrace_warnings INTERFACE ${geotrace_fuzz_sanitizers})

add_library(geotrace_fuzz_entries STATIC fuzz_entries.cpp)
target_link_libraries(geotrace_fuzz_entries PUBLIC geotrace_engine PRIVATE geotrace_warnings)

foreach(entry read_obj read_ply read_off trace)
  string(REPLACE "read_" "" name ${entry})
  add_executable(fuzz_${name} fuzz_main.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE GEOTRACE_FUZZ_ENTRY=${entry})
  target_link_libraries(fuzz_${name} PRIVATE geotrace_fuzz_entries geotrace_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
