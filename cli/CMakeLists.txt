# The geotrace program: main.cpp dispatches to one file per command; options.cpp holds what they
# share (mesh options, value parsers, flag names), progress.cpp the progress bar. With
# GEOTRACE_MPI, mpi_job.cpp and mpi_trace.cpp share trace's batch among the ranks of an MPI job;
# without it mpi_job_off.cpp answers that there is one process.
add_executable(geotrace
  main.cpp
  options.cpp
  progress.cpp
  info.cpp
  eval.cpp
  seeds.cpp
  trace.cpp
  expmap.cpp
  render.cpp
)
if(GEOTRACE_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(geotrace PRIVATE mpi_job.cpp mpi_trace.cpp)
  target_link_libraries(geotrace PRIVATE MPI::MPI_CXX)
else()
  target_sources(geotrace PRIVATE mpi_job_off.cpp mpi_trace_off.cpp)
endif()
target_link_libraries(geotrace PRIVATE geotrace_engine geotrace_formats geotrace_render CLI11::CLI11 geotrace_warnings)
set_target_properties(geotrace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
