#include "paths.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "geotrace/engine/names.h"

namespace geotrace::python {

namespace {

// A slab of jobs is sized to take about this long, so that Ctrl-C is answered within a fraction
// of a second and the pipeline's start and drain (a few chunks) stay a small share of a slab.
constexpr double kSlabSeconds = 0.2;
constexpr std::size_t kFirstSlab = 64, kMaxSlab = std::size_t(1) << 20;

// The columns, filled in job order by the batch's serial stage.
struct Columns {
  std::vector<double> points, surface_points, bary, direction_xyz, length_mesh, length_surface;
  std::vector<std::int64_t> faces, offsets{0}, seed, direction, steps, fallback_steps;
  std::vector<std::uint8_t> crossing, termination;
  std::vector<std::string> message;

  void add(const BatchJob& job, const GeodesicPath& path) {
    for (const PathPoint& q : path.points) {
      points.insert(points.end(), {q.xyz.x, q.xyz.y, q.xyz.z});
      surface_points.insert(surface_points.end(), {q.surface_xyz.x, q.surface_xyz.y, q.surface_xyz.z});
      bary.insert(bary.end(), q.point.bary.begin(), q.point.bary.end());
      faces.push_back(std::int64_t(q.point.face.idx()));
      crossing.push_back(q.crossing ? 1 : 0);
    }
    offsets.push_back(std::int64_t(faces.size()));
    seed.push_back(std::int64_t(job.seed));
    direction.push_back(std::int64_t(job.direction_index));
    direction_xyz.insert(direction_xyz.end(), {job.direction.x, job.direction.y, job.direction.z});
    termination.push_back(std::uint8_t(path.termination));
    length_mesh.push_back(path.length_mesh);
    length_surface.push_back(path.length_surface);
    steps.push_back(std::int64_t(path.steps));
    fallback_steps.push_back(std::int64_t(path.fallback_steps));
    message.push_back(path.message);
  }
};

// `values` moved into a numpy array of `shape` that owns them (no copy).
template <class T>
py::array owned(std::vector<T>&& values, std::vector<py::ssize_t> shape, const py::dtype& dtype = py::dtype::of<T>()) {
  auto* heap = new std::vector<T>(std::move(values));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array(dtype, std::move(shape), heap->data(), owner);
}

py::dict arrays_of(Columns&& c) {
  const auto points = py::ssize_t(c.faces.size()), paths = py::ssize_t(c.seed.size());
  py::dict d;
  d["points"] = owned(std::move(c.points), {points, 3});
  d["surface_points"] = owned(std::move(c.surface_points), {points, 3});
  d["faces"] = owned(std::move(c.faces), {points});
  d["bary"] = owned(std::move(c.bary), {points, 3});
  d["crossing"] = owned(std::move(c.crossing), {points}, py::dtype("bool"));
  d["offsets"] = owned(std::move(c.offsets), {paths + 1});
  d["seed"] = owned(std::move(c.seed), {paths});
  d["direction"] = owned(std::move(c.direction), {paths});
  d["direction_xyz"] = owned(std::move(c.direction_xyz), {paths, 3});
  d["termination_code"] = owned(std::move(c.termination), {paths});
  d["length_mesh"] = owned(std::move(c.length_mesh), {paths});
  d["length_surface"] = owned(std::move(c.length_surface), {paths});
  d["steps"] = owned(std::move(c.steps), {paths});
  d["fallback_steps"] = owned(std::move(c.fallback_steps), {paths});
  d["message"] = py::cast(c.message);
  std::vector<std::string> names;
  for (const auto& e : EnumTable<Termination>::entries) {
    if (std::size_t(e.value) != names.size()) throw std::logic_error("Termination codes are not 0, 1, 2, ...");
    names.emplace_back(e.name);
  }
  d["termination_names"] = py::cast(names);
  return d;
}

// The next slab's size from how long the last one took.
std::size_t next_slab(std::size_t slab, double seconds) {
  const double wanted = seconds > 0.0 ? double(slab) * kSlabSeconds / seconds : double(kMaxSlab);
  return std::clamp(std::size_t(std::min(wanted, double(2 * slab))), kFirstSlab, kMaxSlab);
}

}  // namespace

py::dict trace_to_arrays(const Model& model, const JobGrid& jobs, const BatchOptions& options) {
  Columns columns;
  std::size_t slab = kFirstSlab;
  for (std::size_t first = 0; first < jobs.size();) {
    const std::size_t count = std::min(slab, jobs.size() - first);
    const auto start = std::chrono::steady_clock::now();
    {
      py::gil_scoped_release free;
      trace_batch(
          model, count, [&](std::size_t i) { return jobs(first + i); }, options,
          [&](std::size_t, const BatchJob& job, GeodesicPath&& path) { columns.add(job, path); });
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    first += count;
    slab = next_slab(slab, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return arrays_of(std::move(columns));
}

}  // namespace geotrace::python
