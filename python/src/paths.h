// A batch traced into numpy arrays: the columns of geotrace.Paths (python/geotrace/_paths.py),
// with the Python interpreter free while the paths are traced.
#pragma once

#include <pybind11/pybind11.h>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/directions.h"
#include "geotrace/engine/model.h"

namespace geotrace::python {

namespace py = pybind11;

// Traces every job of `jobs` (seed-major, like `geotrace trace`) and returns a dict of arrays:
// per point points, surface_points, faces, bary, crossing; per path offsets (n + 1), seed,
// direction, direction_xyz, termination_code, length_mesh, length_surface, steps,
// fallback_steps, message; and termination_names, the codes' names. Called with the GIL held;
// releases it while tracing, in slabs of jobs, and between slabs lets Python handle its signals:
// Ctrl-C stops the batch there with KeyboardInterrupt. Slabs change nothing in the result, which
// depends only on each job.
py::dict trace_to_arrays(const Model& model, const JobGrid& jobs, const BatchOptions& options);

}  // namespace geotrace::python
