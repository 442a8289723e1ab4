# Output writers and readers: paths (JSON, CSV, OBJ, summary CSV, npy folder), the paths reader, the info and
# eval documents, the exponential map's OBJ, atomic files. nlohmann-json stays private.
add_library(geotrace_formats
  src/atomic_file.cpp
  src/evaluation.cpp
  src/expmap_obj.cpp
  src/expmap_writer.cpp
  src/info.cpp
  src/npy_writer.cpp
  src/path_writer.cpp
  src/paths_reader.cpp
)
add_library(geotrace::formats ALIAS geotrace_formats)
target_include_directories(geotrace_formats PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(geotrace_formats PUBLIC geotrace_engine PRIVATE nlohmann_json::nlohmann_json geotrace_warnings)
