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
  src/render.cpp
)
add_library(geotrace::engine ALIAS geotrace_engine)
target_include_directories(geotrace_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geotrace_engine PUBLIC geotrace_accel nlohmann_json::nlohmann_json PRIVATE geotrace_warnings)
# stb_image_write (libstb-dev) writes the PNGs; header-only, compiled into render.cpp.
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
target_include_directories(geotrace_engine SYSTEM PRIVATE ${STB_INCLUDE_DIR})

add_executable(geotrace src/main.cpp)
target_link_libraries(geotrace PRIVATE geotrace_engine CLI11::CLI11 geotrace_warnings)
set_target_properties(geotrace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# geotrace::geotrace, the one target library users link.
add_library(geotrace_lib INTERFACE)
target_link_libraries(geotrace_lib INTERFACE geotrace_engine)
set_target_properties(geotrace_lib PROPERTIES EXPORT_NAME geotrace)
add_library(geotrace::geotrace ALIAS geotrace_lib)
