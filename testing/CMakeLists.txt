# What the tests and the benchmarks share: ground-truth geodesics of smooth surfaces, M-hat's
# distance from them (surface_accuracy.h), where the
# mesh files are (the shared folder, the bundled meshes) and OBJ text of a soup. Neither links
# the other.
add_library(geotrace_testing STATIC
  src/reference_geodesic.cpp
  src/meshes.cpp
  src/surface_accuracy.cpp
)
target_include_directories(geotrace_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geotrace_testing PUBLIC geotrace_mesh PRIVATE geotrace_surface geotrace_warnings)
target_compile_definitions(geotrace_testing PRIVATE
  GEOTRACE_SHARED_MESHES="${GEOTRACE_SHARED_MESHES}"
  GEOTRACE_BUNDLED_MESHES="${PROJECT_SOURCE_DIR}/examples/data")
