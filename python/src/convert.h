// Python arguments into the library's types, checked. Every failure is an InputError whose
// message names the argument and the element at fault (ValueError in Python: module.cpp).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "geotrace/engine/directions.h"
#include "geotrace/engine/model.h"
#include "geotrace/engine/path.h"
#include "geotrace/engine/seed.h"

namespace geotrace::python {

namespace py = pybind11;

using Rows = py::array_t<double, py::array::c_style>;

// `object` as a C-order float64 array of shape (n, 3), or (3,) read as one row when
// `allow_single` (no copy when it already is one). Throws InputError naming `name`.
Rows float_rows(const py::handle& object, const char* name, bool allow_single = false);
// The rows of such an array as points or vectors (a view of its memory).
std::span<const Vec3> as_vec3(const Rows& rows);

// Triangles (m, 3) of vertex ids: a view of a C-order uint32 array, else a checked copy of any
// other integer array. Ids are checked against the vertex count by model_from_arrays.
struct Triangles {
  py::array keep;  // the array viewed
  std::vector<std::array<std::uint32_t, 3>> copy;
  std::span<const std::array<std::uint32_t, 3>> view;
};
Triangles triangles(const py::handle& object, std::size_t vertex_count);

// A 1-D integer array (or one integer) of ids, as int64; floats and booleans are refused.
std::vector<std::int64_t> integer_ids(const py::handle& object, const char* name);

// Seeds as Model.trace takes them: vertex ids (an integer array or one integer), seed strings
// (one or a sequence: "v:3", "f:F:B0,B1,B2", "e:V0,V1:T", "p:X,Y,Z") or points ((k, 3) floats,
// or one (3,) point) whose closest mesh points are the seeds.
std::vector<Seed> seeds(const py::handle& object);

// Exactly one of the three ways to give directions (None for the other two).
DirectionSet directions(const py::handle& vectors, const py::handle& count, const py::handle& angles);

// A length argument: a float (absolute) or text, "0.0625h" (a multiple of the mean edge length
// h) or "0.01"; and the step, which may also be "auto".
Length length_argument(const py::handle& object, const char* name);
void set_step(TraceOptions& options, const py::handle& step, const py::handle& tolerance);

// The library's load options from the keyword arguments; names as geotrace's CLI spells them.
LoadOptions load_options(const std::string& normals, bool normalize, bool split_nonmanifold, const std::string& surface,
                         const std::string& edge_plane);
// A load error with the library's option names replaced by the keyword arguments that set them.
std::string with_keywords(const std::string& message);

}  // namespace geotrace::python
