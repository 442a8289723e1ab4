add_library(geotrace_mesh
  src/format.cpp
  src/soup.cpp
  src/io.cpp
  src/io_obj.cpp
  src/io_obj_fast.cpp
  src/io_ply.cpp
  src/io_off.cpp
  src/halfedge_mesh.cpp
  src/build.cpp
  src/huge_pages.cpp
  src/normals.cpp
  src/normal_fit.cpp
  src/stats.cpp
  src/generators.cpp
  src/generated.cpp
)
target_compile_features(geotrace_mesh PUBLIC cxx_std_20)
add_library(geotrace::mesh ALIAS geotrace_mesh)
target_include_directories(geotrace_mesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geotrace_mesh
  PUBLIC TBB::tbb
  PRIVATE tinyobjloader::tinyobjloader_double $<BUILD_INTERFACE:geotrace_warnings>)
set_target_properties(geotrace_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The OBJ fast path repeats tinyobjloader's decimal parser operation for operation; a fused
# multiply-add (with -march flags that allow FMA) would change its last bit.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/io_obj_fast.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()
