// geotrace._geotrace: the C++ half of the Python module. The package's Python files
// (python/geotrace/) wrap it in the documented API; docs/python.md describes both.
//
// Every call that traces, builds or maps releases the GIL while it works, so that Python threads
// run alongside it. Library errors become geotrace.InputError and geotrace.TopologyError, both
// subclasses of ValueError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "convert.h"
#include "geotrace/engine/directions.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/trace.h"
#include "geotrace/formats/info.h"
#include "geotrace/formats/npy_writer.h"
#include "geotrace/geotrace.h"
#include "geotrace/version.h"
#include "paths.h"

namespace geotrace::python {

namespace {

using ModelPtr = std::shared_ptr<const Model>;

struct LoadArguments {
  std::string normals, surface, edge_plane;
  bool normalize, split_nonmanifold;
  std::optional<bool> repair_normals;
  LoadOptions options() const {
    LoadOptions o = load_options(normals, normalize, split_nonmanifold, surface, edge_plane);
    o.repair_normals = repair_normals;
    return o;
  }
};

// Runs `build` without the GIL, its load errors worded with the keyword arguments.
template <class F>
ModelPtr built(F&& build) {
  try {
    py::gil_scoped_release free;
    return std::make_shared<const Model>(build());
  } catch (const TopologyError& e) {
    throw TopologyError(with_keywords(e.what()));
  } catch (const InputError& e) {
    throw InputError(with_keywords(e.what()));
  }
}

ModelPtr load(const std::string& path, const LoadArguments& a) {
  const LoadOptions options = a.options();
  return built([&] { return load_model(path, options); });
}

ModelPtr from_arrays(const py::handle& V, const py::handle& F, const py::handle& N, const LoadArguments& a) {
  const LoadOptions options = a.options();
  const Rows positions = float_rows(V, "V");
  const Triangles faces = triangles(F, std::size_t(positions.shape(0)));
  std::optional<Rows> normals;
  if (!N.is_none()) {
    normals = float_rows(N, "N");
    if (normals->shape(0) != positions.shape(0))
      throw InputError("N: " + std::to_string(normals->shape(0)) + " normals for " +
                       std::to_string(positions.shape(0)) + " vertices");
  }
  const std::span<const Vec3> n = normals ? as_vec3(*normals) : std::span<const Vec3>{};
  return built([&] { return model_from_arrays(as_vec3(positions), faces.view, n, options); });
}

Method method_argument(const std::string& name) {
  const std::optional<Method> m = parse_enum<Method>(name);
  if (!m) throw InputError("method '" + name + "': expected png1 or straightest");
  return *m;
}

TraceOptions trace_options(const py::handle& step, const py::handle& tolerance, bool adaptive,
                           const std::string& projection) {
  TraceOptions options;
  set_step(options, step, tolerance, adaptive);
  options.adaptive = adaptive;
  const std::optional<Projection> p = parse_enum<Projection>(projection);
  if (!p) throw InputError("projection '" + projection + "': expected normal or parametric");
  options.projection = *p;
  return options;
}

// Job i of pairs: start i in direction i of the set's vectors or angles, seed and direction
// labels i (as `geotrace trace --jobs` numbers its lines); each direction made tangent like
// JobGrid's, so that a pair traces what the grid traces for that seed and direction.
std::vector<BatchJob> paired_jobs(const Model& model, const Starts& starts, const DirectionSet& set) {
  if (set.evenly > 0) throw InputError("pairs=True takes directions or angles, one per seed, not n_directions");
  const std::size_t k = set.size();
  if (k != starts.size())
    throw InputError("pairs=True: " + std::to_string(starts.size()) + " seeds but " + std::to_string(k) + " " +
                     (set.vectors.empty() ? "angles" : "directions") + ": give one per seed");
  std::vector<BatchJob> jobs(k);
  for (std::size_t i = 0; i < k; ++i) {
    BatchJob& j = jobs[i];
    j.start = starts.points[i];
    j.seed = j.direction_index = i;
    const Vec3 v = set.vectors.empty() ? direction_at_angle(model, j.start, set.angles[i]) : set.vectors[i];
    const std::optional<Vec3> d = tangent_direction(model, j.start, v);
    if (!d)
      throw InputError(starts.names[i] + ": directions[" + std::to_string(i) +
                       "] is parallel to the surface normal there");
    j.direction = *d;
  }
  return jobs;
}

py::dict trace(const ModelPtr& model, const py::handle& seed_arg, const py::handle& length_arg,
               const py::handle& vectors, const py::handle& count, const py::handle& angles, const py::handle& step,
               const py::handle& tolerance, bool adaptive, const std::string& method, const std::string& projection,
               int threads, bool pairs, bool tangents) {
  const Starts starts = python::starts(*model, seed_arg);
  DirectionSet set = directions(vectors, count, angles);
  if (threads < 0) throw InputError("threads must be 0 (all cores) or positive, got " + std::to_string(threads));
  const Lengths lengths = python::lengths(length_arg);
  BatchOptions options{.method = method_argument(method), .trace = trace_options(step, tolerance, adaptive, projection),
                       .threads = threads};
  options.trace.tangents = tangents;
  const std::vector<BatchJob> paired = pairs ? paired_jobs(*model, starts, set) : std::vector<BatchJob>{};
  const std::size_t paths = pairs ? paired.size() : starts.size() * set.size();
  check_lengths(*model, options.method, options.trace, lengths, paths);
  options.trace.length = lengths.per_path.empty() ? lengths.each : lengths.per_path[0];
  check_trace_options(*model, options.method, options.trace);
  const auto with_length = [&](BatchJob j, std::size_t i) {
    if (!lengths.per_path.empty()) j.length = lengths.per_path[i];
    return j;
  };
  py::dict arrays;
  if (pairs) {
    arrays = trace_to_arrays(*model, paths, [&](std::size_t i) { return with_length(paired[i], i); }, options);
  } else {
    const JobGrid grid(*model, starts.points, std::move(set));
    if (const std::optional<NormalDirection> parallel = grid.normal_direction())
      throw InputError(starts.names[parallel->seed] + ": directions[" + std::to_string(parallel->vector) +
                       "] is parallel to the surface normal there");
    arrays = trace_to_arrays(*model, paths, [&](std::size_t i) { return with_length(grid(i), i); }, options);
  }
  const double h = model->mean_edge_length();
  const bool automatic = options.method == Method::png1 && options.trace.control == StepControl::automatic;
  arrays["mesh"] = model->path();
  arrays["method"] = to_string(options.method);
  arrays["length"] = lengths.per_path.empty() ? py::object(py::float_(lengths.each)) : py::object(py::none());
  arrays["step"] = automatic ? py::object(py::str("auto")) : py::object(py::float_(options.trace.step.length(h)));
  arrays["tolerance"] = automatic ? py::object(py::float_(options.trace.tolerance.length(h))) : py::object(py::none());
  return arrays;
}

// Vectors carried from the start frames to the end frames: row i by geotrace::transport() with
// path i's frames, so that Python's transport is the library's, bit for bit.
py::array transport_rows(const py::handle& start_tangent, const py::handle& start_normal, const py::handle& end_tangent,
                         const py::handle& end_normal, const py::handle& vectors) {
  const Rows st = float_rows(start_tangent, "start_tangent"), sn = float_rows(start_normal, "start_normal"),
             et = float_rows(end_tangent, "end_tangent"), en = float_rows(end_normal, "end_normal");
  const Rows v = float_rows(vectors, "vectors");
  const py::ssize_t n = st.shape(0);
  if (v.shape(0) != n)
    throw InputError("vectors: " + std::to_string(v.shape(0)) + " vectors for " + std::to_string(n) +
                     " paths (one per path)");
  if (sn.shape(0) != n || et.shape(0) != n || en.shape(0) != n) throw InputError("transport: frames of unequal counts");
  const std::span<const Vec3> a = as_vec3(st), b = as_vec3(sn), c = as_vec3(et), d = as_vec3(en), x = as_vec3(v);
  Rows out({n, py::ssize_t(3)});
  auto* w = reinterpret_cast<Vec3*>(out.mutable_data());
  GeodesicPath frames;
  for (std::size_t i = 0; i < std::size_t(n); ++i) {
    frames.start_tangent = a[i], frames.start_normal = b[i], frames.end_tangent = c[i], frames.end_normal = d[i];
    w[i] = geotrace::transport(frames, x[i]);
  }
  return out;
}

// One seed: a vertex id, a seed string, a point or one (face, bary).
SurfacePoint one_seed(const Model& model, const py::handle& seed) {
  const Starts s = starts(model, seed);
  if (s.size() != 1) throw InputError("seed: expected one seed, got " + std::to_string(s.size()));
  return s.points[0];
}

// n_directions: None (auto: 0) or at least 3.
int ray_count(const py::handle& n_directions) {
  if (n_directions.is_none()) return 0;
  const long long n = n_directions.cast<long long>();
  if (n < 3 || n > 1000000)
    throw InputError("n_directions must be None (automatic) or from 3 to 1000000, got " + std::to_string(n));
  return int(n);
}

py::array expmap(const ModelPtr& model, const py::handle& seed, double radius, const py::handle& n_directions,
                 const py::handle& step, const py::handle& tolerance, const std::string& method, int threads) {
  if (threads < 0) throw InputError("threads must be 0 (all cores) or positive, got " + std::to_string(threads));
  ExpMapOptions options{.radius = radius, .directions = ray_count(n_directions), .method = method_argument(method),
                        .trace = trace_options(step, tolerance, false, "normal"), .threads = threads};
  const SurfacePoint start = one_seed(*model, seed);
  ExpMap map;
  {
    py::gil_scoped_release free;
    map = compute_expmap(*model, start, options);
  }
  py::array_t<double> uv({py::ssize_t(map.uv.size()), py::ssize_t(2)});
  auto w = uv.mutable_unchecked<2>();
  for (std::size_t v = 0; v < map.uv.size(); ++v)
    for (int k = 0; k < 2; ++k)
      w(py::ssize_t(v), k) = map.uv[v] ? (*map.uv[v])[std::size_t(k)] : std::numeric_limits<double>::quiet_NaN();
  return uv;
}

// Many seeds' maps, sparse: the arrays of geotrace.ExpMaps. Mapped in slabs of seeds, the GIL
// released, so that Ctrl-C (checked between slabs) stops a long batch.
py::dict expmaps(const ModelPtr& model, const py::handle& seed_arg, double radius, const py::handle& n_directions,
                 const py::handle& step, const py::handle& tolerance, const std::string& method, int threads) {
  if (threads < 0) throw InputError("threads must be 0 (all cores) or positive, got " + std::to_string(threads));
  const Starts starts = python::starts(*model, seed_arg);
  ExpMapOptions options{.radius = radius, .directions = ray_count(n_directions), .method = method_argument(method),
                        .trace = trace_options(step, tolerance, false, "normal"), .threads = threads};
  // What meta.json calls "rays": the count asked for, or the automatic count before bisection.
  const int rays = options.directions != 0 ? options.directions : auto_directions(*model, radius);
  std::vector<std::int64_t> offsets{0}, unmapped, ray_count;
  std::vector<std::uint32_t> vertex;
  std::vector<double> uv, frame;
  const std::size_t count = starts.size();
  offsets.reserve(count + 1);
  unmapped.reserve(count);
  ray_count.reserve(count);
  frame.reserve(9 * count);
  const std::span<const SurfacePoint> all(starts.points);
  const auto add = [&](const SeedExpMap& map) {
    vertex.insert(vertex.end(), map.vertex.begin(), map.vertex.end());
    for (const auto& [u, v] : map.uv) uv.push_back(u), uv.push_back(v);
    for (const Vec3& e : {map.frame.u, map.frame.v, map.frame.normal}) frame.insert(frame.end(), {e.x, e.y, e.z});
    offsets.push_back(std::int64_t(vertex.size()));
    unmapped.push_back(std::int64_t(map.unmapped));
    ray_count.push_back(map.directions);
  };
  if (count == 0) {
    py::gil_scoped_release free;
    compute_expmaps(*model, all, options, add);  // checks the options all the same
  }
  // Slabs of about 0.2 s each (at most doubling from one to the next), so that Ctrl-C is felt soon.
  for (std::size_t first = 0, slab = 1; first < count;) {
    const std::size_t n = std::min(slab, count - first);
    const auto start = std::chrono::steady_clock::now();
    {
      py::gil_scoped_release free;
      compute_expmaps(*model, all.subspan(first, n), options, add);
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    first += n;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double wanted = seconds > 0.0 ? double(n) * 0.2 / seconds : double(2 * n);
    slab = std::clamp<std::size_t>(std::size_t(std::min(wanted, double(2 * n))), 1, 4096);
  }
  const auto array = [](auto& values, std::vector<py::ssize_t> shape) {
    using T = typename std::decay_t<decltype(values)>::value_type;
    py::array_t<T> out(shape);
    std::copy(values.begin(), values.end(), out.mutable_data());
    return out;
  };
  py::dict d;
  d["offsets"] = array(offsets, {py::ssize_t(count + 1)});
  d["vertex"] = array(vertex, {py::ssize_t(vertex.size())});
  d["uv"] = array(uv, {py::ssize_t(vertex.size()), 2});
  d["frame"] = array(frame, {py::ssize_t(count), 3, 3});
  d["unmapped"] = array(unmapped, {py::ssize_t(count)});
  d["ray_count"] = array(ray_count, {py::ssize_t(count)});
  d["rays"] = rays;
  d["radius"] = radius;
  d["method"] = to_string(options.method);
  d["seeds"] = py::cast(starts.texts);
  return d;
}

py::tuple evaluate(const ModelPtr& model, const py::handle& faces, const py::handle& bary) {
  const std::vector<std::int64_t> f = integer_ids(faces, "faces");
  const Rows b = float_rows(bary, "bary", true);
  if (std::size_t(b.shape(0)) != f.size())
    throw InputError("faces and bary: " + std::to_string(f.size()) + " faces but " + std::to_string(b.shape(0)) +
                     " barycentric rows");
  py::array_t<double> points({py::ssize_t(f.size()), py::ssize_t(3)}), normals({py::ssize_t(f.size()), py::ssize_t(3)});
  auto p = points.mutable_unchecked<2>();
  auto n = normals.mutable_unchecked<2>();
  const std::span<const Vec3> rows = as_vec3(b);
  for (std::size_t i = 0; i < f.size(); ++i) {
    SurfacePoint at;
    try {
      at = face_point(*model, face_id(*model, f[i], "face"), {rows[i].x, rows[i].y, rows[i].z});
    } catch (const InputError& e) {
      throw InputError("faces[" + std::to_string(i) + "]: " + e.what());
    }
    const SurfaceSample s = model->surface().eval(at);
    for (int k = 0; k < 3; ++k) {
      p(py::ssize_t(i), k) = s.position[k];
      n(py::ssize_t(i), k) = s.normal[k];
    }
  }
  return py::make_tuple(points, normals);
}

// potpourri3d's tracing convention (python/geotrace/_tracer.py): the length is the norm of the
// direction's tangent part at the start; the path is the polyline on M, cut after
// `max_iterations` edge crossings (png1: at the point on the k-th edge it crosses) or faces
// (straightest: its step guard).
py::array trace_polyline(const ModelPtr& model, const SurfacePoint& start, const py::handle& direction_arg,
                         const py::handle& max_iterations, const std::string& method, const py::handle& step) {
  const Vec3 direction = as_vec3(float_rows(direction_arg, "direction_xyz", true))[0];
  TraceOptions options = trace_options(step, py::none(), false, "normal");
  const Method m = method_argument(method);
  check_surface_point(model->mesh(), start);
  const Vec3 normal = model->surface().eval(start).normal;
  const Vec3 tangent = direction - dot(direction, normal) * normal;
  options.length = norm(tangent);
  if (!std::isfinite(options.length) || !(options.length > 1e-12 * norm(direction)))
    throw InputError("direction_xyz: zero, not finite or normal to the surface at the start");
  std::optional<std::size_t> cut;
  if (!max_iterations.is_none()) {
    const long long k = max_iterations.cast<long long>();
    if (k < 1) throw InputError("max_iterations must be positive, got " + std::to_string(k));
    cut = std::size_t(k);
    if (m == Method::straightest) options.max_steps = std::size_t(k);
  }
  GeodesicPath path;
  {
    py::gil_scoped_release free;
    path = geotrace::trace(*model, m, start, direction, options);
  }
  // An edge crossing: a point after the start that the next point leaves for another face (the
  // crossing is labelled with the face it leaves). Not PathPoint::crossing: automatic steps end on
  // the edges they cross, as step points, and a fixed step may end on one too.
  std::size_t end = path.points.size(), crossed = 0;
  if (cut && m == Method::png1)
    for (std::size_t i = 1; i + 1 < path.points.size(); ++i)
      if (path.points[i + 1].point.face != path.points[i].point.face && ++crossed == *cut) {
        end = i + 1;
        break;
      }
  py::array_t<double> xyz({py::ssize_t(end), py::ssize_t(3)});
  auto w = xyz.mutable_unchecked<2>();
  for (std::size_t i = 0; i < end; ++i)
    for (int k = 0; k < 3; ++k) w(py::ssize_t(i), k) = path.points[i].xyz[k];
  return xyz;
}

void bind_model(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<Model, std::shared_ptr<Model>>(m, "_Model")
      .def_static(
          "load",
          [](const std::string& path, const std::string& normals, bool normalize, bool split_nonmanifold,
             const std::string& surface, const std::string& edge_plane, std::optional<bool> repair_normals) {
            return std::const_pointer_cast<Model>(
                load(path, {normals, surface, edge_plane, normalize, split_nonmanifold, repair_normals}));
          },
          "path"_a, "normals"_a, "normalize"_a, "split_nonmanifold"_a, "surface"_a, "edge_plane"_a,
          "repair_normals"_a = py::none())
      .def_static(
          "from_arrays",
          [](const py::object& V, const py::object& F, const py::object& N, const std::string& normals, bool normalize,
             bool split_nonmanifold, const std::string& surface, const std::string& edge_plane,
             std::optional<bool> repair_normals) {
            return std::const_pointer_cast<Model>(
                from_arrays(V, F, N, {normals, surface, edge_plane, normalize, split_nonmanifold, repair_normals}));
          },
          "V"_a, "F"_a, "N"_a, "normals"_a, "normalize"_a, "split_nonmanifold"_a, "surface"_a, "edge_plane"_a,
          "repair_normals"_a = py::none())
      .def("info_json", [](const Model& model) { return info_json(model); })
      .def_property_readonly("vertex_count", [](const Model& model) { return model.mesh().vertex_count(); })
      .def_property_readonly("face_count", [](const Model& model) { return model.mesh().face_count(); })
      .def_property_readonly("mean_edge_length", &Model::mean_edge_length)
      .def_property_readonly("path", &Model::path)
      .def("trace", &trace, "seeds"_a, "length"_a, "directions"_a, "n_directions"_a, "angles"_a, "step"_a,
           "tolerance"_a, "adaptive"_a, "method"_a, "projection"_a, "threads"_a, "pairs"_a, "tangents"_a)
      .def("expmap", &expmap, "seed"_a, "radius"_a, "n_directions"_a, "step"_a, "tolerance"_a, "method"_a, "threads"_a)
      .def("expmaps", &expmaps, "seeds"_a, "radius"_a, "n_directions"_a, "step"_a, "tolerance"_a, "method"_a, "threads"_a)
      .def("eval", &evaluate, "faces"_a, "bary"_a)
      .def(
          "trace_from_vertex",
          [](const ModelPtr& model, std::int64_t v, const py::object& direction, const py::object& max_iterations,
             const std::string& method, const py::object& step) {
            const SurfacePoint start = resolve_seed(*model, Seed{.kind = Seed::Kind::vertex, .text = "v:" + std::to_string(v), .ids = {v, 0}});
            return trace_polyline(model, start, direction, max_iterations, method, step);
          },
          "start_vert"_a, "direction_xyz"_a, "max_iterations"_a, "method"_a, "step"_a)
      .def(
          "trace_from_face",
          [](const ModelPtr& model, std::int64_t f, const py::object& bary, const py::object& direction,
             const py::object& max_iterations, const std::string& method, const py::object& step) {
            const Vec3 b = as_vec3(float_rows(bary, "bary_coords", true))[0];
            const SurfacePoint start = face_point(*model, face_id(*model, f, "start_face"), {b.x, b.y, b.z});
            return trace_polyline(model, start, direction, max_iterations, method, step);
          },
          "start_face"_a, "bary_coords"_a, "direction_xyz"_a, "max_iterations"_a, "method"_a, "step"_a);
}

}  // namespace

}  // namespace geotrace::python

PYBIND11_MODULE(_geotrace, m) {
  namespace py = pybind11;
  m.doc() = "geotrace's C++ core; import geotrace for the documented API";
  m.attr("__version__") = GEOTRACE_VERSION_STRING;
  // The npy folder's arrays as the program writes them: (name, dtype, rows, meaning), in order.
  m.def("npy_arrays", [] {
    py::list arrays;
    for (const geotrace::NpyArrayInfo& a : geotrace::npy_arrays())
      arrays.append(py::make_tuple(a.name, a.descr, a.rows, a.meaning));
    return arrays;
  });
  static py::exception<geotrace::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<geotrace::TopologyError> topology_error(m, "TopologyError", PyExc_ValueError);
  input_error.attr("__module__") = "geotrace";
  topology_error.attr("__module__") = "geotrace";
  // The same text as in geotrace/__init__.pyi (python/tests/test_stubs.py compares them).
  input_error.attr("__doc__") =
      "Bad input to geotrace: a file, an array, a seed, a length or an option. The one-line\n"
      "message names the argument and the element at fault. A ValueError.";
  topology_error.attr("__doc__") =
      "A mesh geotrace cannot build: non-manifold edges or vertices (split_nonmanifold=True\n"
      "splits the vertices). A ValueError.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const geotrace::TopologyError& e) {
      topology_error(e.what());
    } catch (const geotrace::Error& e) {
      input_error(e.what());
    }
  });
  geotrace::python::bind_model(m);
  using namespace pybind11::literals;
  m.def("transport", &geotrace::python::transport_rows, "start_tangent"_a, "start_normal"_a, "end_tangent"_a,
        "end_normal"_a, "vectors"_a);
}
