add_library(geotrace_engine
  src/model.cpp
  src/seed.cpp
  src/path.cpp
  src/trace.cpp
  src/png1/tracer.cpp
  src/png1/step_solver.cpp
  src/png1/section.cpp
  src/png1/integrator.cpp
  src/png1/polyline.cpp
  src/straightest.cpp
  src/check.cpp
  src/expmap.cpp
  src/batch.cpp
  src/arrays.cpp
  src/names.cpp
  src/directions.cpp
)
target_compile_features(geotrace_engine PUBLIC cxx_std_20)
add_library(geotrace::engine ALIAS geotrace_engine)
# <geotrace/version.h> from the project version.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${PROJECT_BINARY_DIR}/include/geotrace/version.h @ONLY)
target_include_directories(geotrace_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(geotrace_engine PUBLIC geotrace_accel geotrace_surface PRIVATE $<BUILD_INTERFACE:geotrace_warnings>)

# geotrace::geotrace, the one target library users link.
add_library(geotrace_lib INTERFACE)
target_link_libraries(geotrace_lib INTERFACE geotrace_engine)
set_target_properties(geotrace_lib PROPERTIES EXPORT_NAME geotrace)
add_library(geotrace::geotrace ALIAS geotrace_lib)
