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
#include "geotrace/engine/trace.h"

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

// A Python face id as face_point takes it: ids that do not fit in 32 bits (negative ones too) are
// out of range of any mesh, the rest face_point checks against the model. `name` names it.
std::uint32_t face_id(const Model& model, std::int64_t f, const char* name);

// Start points, each with its name for messages: every form seeds() takes, resolved on the model
// (named by the seed's text, "seed 'v:3'"), or a tuple (faces, bary) of a (k,) integer array and
// a (k, 3) float array (or one face id and one (3,) row), the form geotrace.Paths gives its points
// and ends in, each a face_point() (named "seeds[i]"). Its errors name the index.
struct Starts {
  std::vector<SurfacePoint> points;
  std::vector<std::string> names;  // for messages: "seed 'v:3'", "seeds[2]"
  std::vector<std::string> texts;  // as seed strings: "v:3", "f:F:B0,B1,B2" for the face form
  std::size_t size() const noexcept { return points.size(); }
};
Starts starts(const Model& model, const py::handle& object);

// Exactly one of the three ways to give directions (None for the other two).
DirectionSet directions(const py::handle& vectors, const py::handle& count, const py::handle& angles);

// The arc length of Model.trace: one number for every path (`each`, checked later with the other
// options by check_trace_options), or a 1-D array of one per path (`per_path`, checked by
// check_lengths).
struct Lengths {
  double each = 0.0;
  std::vector<double> per_path;
};
Lengths lengths(const py::handle& object);
// The per-path lengths checked for `paths` paths traced with `options`: as many as paths, each
// as check_trace_length() wants it; InputError naming the index (length[i]) otherwise.
void check_lengths(const Model& model, Method method, const TraceOptions& options, const Lengths& lengths,
                   std::size_t paths);

// A length argument: a float (absolute) or text, "0.0625h" (a multiple of the mean edge length
// h) or "0.01"; and the step, which may also be "auto". A step of None is the default: the
// automatic step, or with `adaptive` (which sets its steps' lengths itself) the library's fixed
// step TraceOptions::step, h/16, as `geotrace trace --adaptive` without --step.
Length length_argument(const py::handle& object, const char* name);
void set_step(TraceOptions& options, const py::handle& step, const py::handle& tolerance, bool adaptive);

// The library's load options from the keyword arguments; names as geotrace's CLI spells them.
LoadOptions load_options(const std::string& normals, bool normalize, bool split_nonmanifold, const std::string& surface,
                         const std::string& edge_plane);
// A load error with the library's option names replaced by the keyword arguments that set them.
std::string with_keywords(const std::string& message);

}  // namespace geotrace::python
