// A batch traced into numpy arrays: the columns of geotrace.Paths (python/geotrace/_paths.py),
// with the Python interpreter free while the paths are traced.
#pragma once

#include <pybind11/pybind11.h>

#include <cstddef>
#include <functional>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/model.h"

namespace geotrace::python {

namespace py = pybind11;

// Traces jobs 0 .. count - 1 (made by `job`, in order) and returns a dict of arrays: per point
// points, surface_points, faces, bary, crossing, and with TraceOptions::tangents tangents; per
// path offsets (n + 1), seed, direction, direction_xyz, length (the job's arc length),
// start_tangent, start_normal, end_tangent, end_normal, end_surface_face, end_surface_bary, termination_code,
// length_mesh, length_surface, steps, fallback_steps, message; and termination_names, the codes'
// names. Called with the GIL held; releases it while tracing, in slabs of jobs, and between slabs
// lets Python handle its signals: Ctrl-C stops the batch there with KeyboardInterrupt. Slabs
// change nothing in the result, which depends only on each job.
py::dict trace_to_arrays(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                         const BatchOptions& options);

}  // namespace geotrace::python
