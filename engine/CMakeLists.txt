add_library(geotrace_engine
  src/model.cpp
  src/seed.cpp
  src/path.cpp
  src/trace.cpp
  src/straightest.cpp
  src/output.cpp
  src/expmap.cpp
  src/batch.cpp
  src/arrays.cpp
  src/info.cpp
)
add_library(geotrace::engine ALIAS geotrace_engine)
target_include_directories(geotrace_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geotrace_engine PUBLIC geotrace_accel nlohmann_json::nlohmann_json PRIVATE geotrace_warnings)

add_executable(geotrace src/main.cpp)
target_link_libraries(geotrace PRIVATE geotrace_engine CLI11::CLI11 geotrace_warnings)
set_target_properties(geotrace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# geotrace::geotrace, the one target library users link.
add_library(geotrace_lib INTERFACE)
target_link_libraries(geotrace_lib INTERFACE geotrace_engine)
set_target_properties(geotrace_lib PROPERTIES EXPORT_NAME geotrace)
add_library(geotrace::geotrace ALIAS geotrace_lib)
