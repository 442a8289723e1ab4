# The Python module `geotrace`: the C++ extension geotrace._geotrace (src/) and the package's
# Python files (geotrace/), laid out together in <build>/python/geotrace, so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import geotrace"
# imports it from the build tree; `cmake --install` puts the package into
# <prefix>/${GEOTRACE_PYTHON_INSTALL_DIR}.
set(package_dir ${PROJECT_BINARY_DIR}/python/geotrace)
# NO_EXTRAS: no link-time optimisation, which pybind11 turns on by default. With it the module's
# exponential maps differed from the program's in the last bits (up to 1.2e-15 in uv, measured
# 2026-12-23) while its traces agreed; without it every result is the program's, bit for bit
# (tests/test_against_cli.py). Hidden visibility, which NO_EXTRAS also drops, is set again.
pybind11_add_module(geotrace_python MODULE NO_EXTRAS src/module.cpp src/convert.cpp src/paths.cpp)
set_target_properties(geotrace_python PROPERTIES OUTPUT_NAME _geotrace LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                                                 CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(geotrace_python PRIVATE geotrace_engine geotrace_formats geotrace_warnings)

set(package_files __init__.py _expmaps.py _model.py _npy.py _paths.py _tracer.py dask.py
                  __init__.pyi dask.pyi py.typed)  # the type stubs (PEP 561)
set(copied)
foreach(f ${package_files})
  add_custom_command(OUTPUT ${package_dir}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/geotrace/${f} ${package_dir}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/geotrace/${f})
  list(APPEND copied ${package_dir}/${f})
endforeach()
add_custom_target(geotrace_python_files ALL DEPENDS ${copied})
add_dependencies(geotrace_python geotrace_python_files)

set(GEOTRACE_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Where `cmake --install` puts the geotrace package, relative to the prefix (Debian's python3 reads /usr/local/lib/python3.X/dist-packages)")
install(TARGETS geotrace_python LIBRARY DESTINATION ${GEOTRACE_PYTHON_INSTALL_DIR}/geotrace)
install(FILES ${copied} DESTINATION ${GEOTRACE_PYTHON_INSTALL_DIR}/geotrace)

# The pytest suite, one ctest per file (so that ctest -j runs them side by side), against this
# build's module and program. Without pytest (python3-pytest) they are not registered.
if(GEOTRACE_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest)
    message(STATUS "geotrace: no Python tests (needs python3-pytest)")
  else()
    file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
    foreach(t ${python_tests})
      get_filename_component(name ${t} NAME_WE)
      add_test(NAME python_${name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
      set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
        "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GEOTRACE_BINARY=$<TARGET_FILE:geotrace>;GEOTRACE_SHARED_MESHES=${GEOTRACE_SHARED_MESHES};GEOTRACE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
        SKIP_RETURN_CODE 77)
    endforeach()
    add_test(NAME python_example COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/trace_sphere.py
             --out ${PROJECT_BINARY_DIR}/python/example)
    set_tests_properties(python_example PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
    add_test(NAME python_example_polygon
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/geodesic_polygon.py
                     --out ${PROJECT_BINARY_DIR}/python/example_polygon --geotrace $<TARGET_FILE:geotrace>)
    set_tests_properties(python_example_polygon PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
    # The README's code blocks as a user pastes them (tests/readme_blocks.py): they call
    # build/geotrace (the build folder linked as build/), build/torus_reference and this module.
    if(TARGET torus_reference)
      add_test(NAME readme_code_blocks
               COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/readme_blocks.py ${PROJECT_SOURCE_DIR}/README.md
                       ${PROJECT_BINARY_DIR})
      set_tests_properties(readme_code_blocks PROPERTIES RUN_SERIAL ON)
      # The same for each page of docs/ with code blocks (skipped, exit 77, should the script leave
      # every block of a page out); docs/mpi.md's run in the MPI build (tests/CMakeLists.txt).
      foreach(page cli formats python benchmarks)
        add_test(NAME docs_blocks_${page}
                 COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/readme_blocks.py
                         ${PROJECT_SOURCE_DIR}/docs/${page}.md ${PROJECT_BINARY_DIR})
        set_tests_properties(docs_blocks_${page} PROPERTIES RUN_SERIAL ON SKIP_RETURN_CODE 77
                             ENVIRONMENT "GEOTRACE_SHARED_MESHES=${GEOTRACE_SHARED_MESHES}")
      endforeach()
    endif()
  endif()
endif()
