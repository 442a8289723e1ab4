# The smooth surface M-hat over the mesh: one PNG1 (or PN) patch per face, built from the mesh
# and its corner normals (docs/architecture.md says why it is a room of its own).
add_library(geotrace_surface
  src/normal_repair.cpp
  src/png1.cpp
)
target_compile_features(geotrace_surface PUBLIC cxx_std_20)
add_library(geotrace::surface ALIAS geotrace_surface)
target_include_directories(geotrace_surface PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geotrace_surface PUBLIC geotrace_mesh PRIVATE $<BUILD_INTERFACE:geotrace_warnings>)
set_target_properties(geotrace_surface PROPERTIES POSITION_INDEPENDENT_CODE ON)
