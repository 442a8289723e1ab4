#include "convert.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "geotrace/engine/names.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/build.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/format.h"
#include "geotrace/mesh/normals.h"

namespace geotrace::python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// numpy's view of `object`, or InputError when numpy cannot make an array of it.
py::array any_array(const py::handle& object, const char* name) {
  py::array a = py::array::ensure(object);
  if (!a) throw InputError(std::string(name) + ": cannot be read as an array");
  return a;
}

char kind_of(const py::array& a) { return a.dtype().kind(); }

bool is_integer_kind(char kind) { return kind == 'i' || kind == 'u'; }

// A text with the first occurrence of `library` replaced by `keyword`.
std::string replaced(std::string message, std::string_view library, std::string_view keyword) {
  if (const std::size_t at = message.find(library); at != std::string::npos)
    message.replace(at, library.size(), keyword);
  return message;
}

Seed vertex_seed(std::int64_t id) {
  return Seed{.kind = Seed::Kind::vertex, .text = "v:" + std::to_string(id), .ids = {id, 0}};
}

Seed point_seed(const Vec3& p) {
  return Seed{.kind = Seed::Kind::point,
              .text = "p:" + format_number(p.x) + "," + format_number(p.y) + "," + format_number(p.z),
              .values = {p.x, p.y, p.z}};
}

std::vector<Seed> string_seeds(const py::handle& object) {
  std::vector<Seed> out;
  if (py::isinstance<py::str>(object)) {
    out.push_back(parse_seed(object.cast<std::string>()));
    return out;
  }
  std::size_t i = 0;
  for (const py::handle item : object) {
    if (!py::isinstance<py::str>(item))
      throw InputError("seeds[" + std::to_string(i) + "]: expected a seed string like 'v:3', got " +
                       std::string(py::str(py::type::of(item).attr("__name__"))));
    out.push_back(parse_seed(item.cast<std::string>()));
    ++i;
  }
  return out;
}

}  // namespace

Rows float_rows(const py::handle& object, const char* name, bool allow_single) {
  const py::array any = any_array(object, name);
  const char kind = kind_of(any);
  if (!(kind == 'f' || is_integer_kind(kind)))
    throw InputError(std::string(name) + ": expected numbers, got an array of dtype " +
                     std::string(py::str(any.dtype())));
  Rows rows = Rows::ensure(any);
  if (!rows) throw InputError(std::string(name) + ": cannot be converted to float64");
  if (allow_single && rows.ndim() == 1 && rows.shape(0) == 3) rows = rows.reshape({py::ssize_t(1), py::ssize_t(3)});
  if (rows.ndim() != 2 || rows.shape(1) != 3)
    throw InputError(std::string(name) + ": expected an array of shape (n, 3), got " + shape_text(rows));
  return rows;
}

std::span<const Vec3> as_vec3(const Rows& rows) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && alignof(Vec3) == alignof(double));
  return {reinterpret_cast<const Vec3*>(rows.data()), std::size_t(rows.shape(0))};
}

Triangles triangles(const py::handle& object, std::size_t vertex_count) {
  Triangles t;
  const py::array any = any_array(object, "F");
  if (!is_integer_kind(kind_of(any)))
    throw InputError("F: expected integer vertex indices, got an array of dtype " + std::string(py::str(any.dtype())));
  if (any.ndim() != 2 || any.shape(1) != 3)
    throw InputError("F: expected an array of shape (m, 3), got " + shape_text(any));
  using U32 = py::array_t<std::uint32_t, py::array::c_style>;
  if (any.dtype().is(py::dtype::of<std::uint32_t>()) && (any.flags() & py::array::c_style)) {
    t.keep = any;
    t.view = {reinterpret_cast<const std::array<std::uint32_t, 3>*>(U32(any).data()), std::size_t(any.shape(0))};
    return t;
  }
  using I64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  const I64 ids = I64::ensure(any);
  const auto r = ids.unchecked<2>();
  t.copy.resize(std::size_t(ids.shape(0)));
  for (py::ssize_t f = 0; f < ids.shape(0); ++f)
    for (py::ssize_t k = 0; k < 3; ++k) {
      const std::int64_t id = r(f, k);
      if (id < 0 || std::uint64_t(id) >= vertex_count)
        throw InputError("F: face " + std::to_string(f) + ": vertex index " + std::to_string(id) + " out of range (" +
                         std::to_string(vertex_count) + " vertices)");
      t.copy[std::size_t(f)][std::size_t(k)] = std::uint32_t(id);
    }
  t.view = t.copy;
  return t;
}

std::vector<std::int64_t> integer_ids(const py::handle& object, const char* name) {
  const py::array any = any_array(object, name);
  if (!is_integer_kind(kind_of(any)))
    throw InputError(std::string(name) + ": expected integer ids, got an array of dtype " +
                     std::string(py::str(any.dtype())));
  if (any.ndim() > 1) throw InputError(std::string(name) + ": expected a 1-D array, got shape " + shape_text(any));
  using I64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  const I64 ids = I64::ensure(any);
  return std::vector<std::int64_t>(ids.data(), ids.data() + ids.size());
}

std::vector<Seed> seeds(const py::handle& object) {
  if (object.is_none()) throw InputError("seeds: give vertex ids, seed strings or points");
  std::vector<Seed> out;
  if (py::isinstance<py::str>(object)) return string_seeds(object);
  const py::array any = any_array(object, "seeds");
  if (any.size() == 0) throw InputError("seeds: no seeds given");
  const char kind = kind_of(any);
  if (kind == 'U' || kind == 'S' || kind == 'O') {
    out = string_seeds(object);
  } else if (is_integer_kind(kind)) {
    for (const std::int64_t id : integer_ids(any, "seeds")) out.push_back(vertex_seed(id));
  } else if (kind == 'f') {
    for (const Vec3& p : as_vec3(float_rows(any, "seeds", true))) out.push_back(point_seed(p));
  } else {
    throw InputError("seeds: expected vertex ids, seed strings or (k, 3) points, got an array of dtype " +
                     std::string(py::str(any.dtype())));
  }
  if (out.empty()) throw InputError("seeds: no seeds given");
  return out;
}

std::uint32_t face_id(const Model& model, std::int64_t f, const char* name) {
  if (f < 0 || f > std::numeric_limits<std::uint32_t>::max())
    throw InputError(std::string(name) + " " + std::to_string(f) + " out of range (the mesh has " +
                     std::to_string(model.mesh().face_count()) + " faces)");
  return std::uint32_t(f);
}

namespace {

// The form (faces, bary): a tuple of two whose second item is 2-D, or an integer and a (3,) row.
// Tuples of vertex ids, seed strings or points never look like it: their second item is a
// number, a string or one point.
bool is_face_form(const py::handle& object) {
  if (!py::isinstance<py::tuple>(object) || py::len(object) != 2) return false;
  const auto pair = py::reinterpret_borrow<py::tuple>(object);
  const py::array bary = py::array::ensure(pair[1]);
  if (!bary) return false;
  if (bary.ndim() == 2) return true;
  const py::array face = py::array::ensure(pair[0]);
  return face && face.ndim() == 0 && is_integer_kind(kind_of(face)) && bary.ndim() == 1;
}

Starts face_starts(const Model& model, const py::tuple& pair) {
  const std::vector<std::int64_t> faces = integer_ids(pair[0], "seeds: faces");
  const Rows bary = float_rows(pair[1], "seeds: bary", true);
  if (std::size_t(bary.shape(0)) != faces.size())
    throw InputError("seeds: " + std::to_string(faces.size()) + " faces but " + std::to_string(bary.shape(0)) +
                     " barycentric rows");
  if (faces.empty()) throw InputError("seeds: no seeds given");
  Starts out;
  const std::span<const Vec3> rows = as_vec3(bary);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const std::string name = "seeds[" + std::to_string(i) + "]";
    try {
      out.points.push_back(face_point(model, face_id(model, faces[i], "face"), {rows[i].x, rows[i].y, rows[i].z}));
    } catch (const InputError& e) {
      throw InputError(name + ": " + e.what());
    }
    out.names.push_back(name);
    char text[160];
    std::snprintf(text, sizeof text, "f:%lld:%.17g,%.17g,%.17g", static_cast<long long>(faces[i]), rows[i].x, rows[i].y,
                  rows[i].z);
    out.texts.emplace_back(text);
  }
  return out;
}

}  // namespace

Starts starts(const Model& model, const py::handle& object) {
  if (is_face_form(object)) return face_starts(model, py::reinterpret_borrow<py::tuple>(object));
  Starts out;
  for (const Seed& s : seeds(object)) {
    out.points.push_back(resolve_seed(model, s));
    out.names.push_back("seed '" + s.text + "'");
    out.texts.push_back(s.text);
  }
  return out;
}

DirectionSet directions(const py::handle& vectors, const py::handle& count, const py::handle& angles) {
  if (int(!vectors.is_none()) + int(!count.is_none()) + int(!angles.is_none()) != 1)
    throw InputError("give exactly one of directions, n_directions or angles");
  DirectionSet set;
  if (!vectors.is_none()) {
    std::size_t i = 0;
    for (const Vec3& v : as_vec3(float_rows(vectors, "directions", true))) {
      const std::optional<Vec3> d = scaled_direction(v);
      if (!d) throw InputError("directions[" + std::to_string(i) + "]: the direction is zero or not finite");
      set.vectors.push_back(*d);
      ++i;
    }
    if (set.vectors.empty()) throw InputError("directions: no directions given");
  } else if (!count.is_none()) {
    if (!py::isinstance<py::int_>(count) || py::isinstance<py::bool_>(count))
      throw InputError("n_directions must be a positive integer");
    const long long n = count.cast<long long>();
    if (n < 1 || n > 1000000000) throw InputError("n_directions must be a positive integer, got " + std::to_string(n));
    set.evenly = std::size_t(n);
  } else {
    const py::array any = any_array(angles, "angles");
    if (!(kind_of(any) == 'f' || is_integer_kind(kind_of(any))) || any.ndim() > 1)
      throw InputError("angles: expected a 1-D array of degrees");
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
    for (py::ssize_t i = 0; i < a.size(); ++i) {
      if (!std::isfinite(a.data()[i])) throw InputError("angles[" + std::to_string(i) + "] must be finite");
      set.angles.push_back(a.data()[i]);
    }
    if (set.angles.empty()) throw InputError("angles: no angles given");
  }
  return set;
}

Length length_argument(const py::handle& object, const char* name) {
  const std::string n(name);
  if (py::isinstance<py::bool_>(object)) throw InputError(n + " must be a number or text like '0.0625h'");
  if (py::isinstance<py::float_>(object) || py::isinstance<py::int_>(object)) {
    const double v = object.cast<double>();
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError(n + " must be positive and finite, got " + format_number(v));
    return Length::absolute(v);
  }
  if (!py::isinstance<py::str>(object)) throw InputError(n + " must be a number or text like '0.0625h'");
  const std::string text = object.cast<std::string>();
  const std::optional<Length> length = parse_length(text);
  if (!length || !(length->value > 0.0))
    throw InputError(n + " '" + text +
                     "': expected a positive number, optionally followed by h (a multiple of the mean edge length)");
  return *length;
}

Lengths lengths(const py::handle& object) {
  if (py::isinstance<py::bool_>(object)) throw InputError("length must be a number or a 1-D array of numbers");
  if (py::isinstance<py::float_>(object) || py::isinstance<py::int_>(object)) return {object.cast<double>(), {}};
  const py::array any = any_array(object, "length");
  const char kind = kind_of(any);
  if (!(kind == 'f' || is_integer_kind(kind)))
    throw InputError("length: expected numbers, got an array of dtype " + std::string(py::str(any.dtype())));
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
  if (values.ndim() == 0) return {values.data()[0], {}};
  if (values.ndim() != 1)
    throw InputError("length: expected a number or a 1-D array of one per path, got shape " + shape_text(values));
  if (values.size() == 0) throw InputError("length: no lengths given");
  return {0.0, std::vector<double>(values.data(), values.data() + values.size())};
}

void check_lengths(const Model& model, Method method, const TraceOptions& options, const Lengths& lengths,
                   std::size_t paths) {
  if (lengths.per_path.empty()) return;
  if (lengths.per_path.size() != paths)
    throw InputError("length: " + std::to_string(lengths.per_path.size()) + " lengths for " + std::to_string(paths) +
                     " paths (one per path)");
  for (std::size_t i = 0; i < paths; ++i) {
    try {
      check_trace_length(model, method, options, lengths.per_path[i]);
    } catch (const InputError& e) {
      throw InputError("length[" + std::to_string(i) + "]: " + e.what());
    }
  }
}

void set_step(TraceOptions& options, const py::handle& step, const py::handle& tolerance, bool adaptive) {
  if (step.is_none()) {
    options.control = adaptive ? StepControl::fixed : StepControl::automatic;
    options.step = TraceOptions{}.step;
  } else if (py::isinstance<py::str>(step) && step.cast<std::string>() == "auto") {
    options.control = StepControl::automatic;
  } else {
    options.control = StepControl::fixed;
    options.step = length_argument(step, "step");
  }
  if (!tolerance.is_none()) options.tolerance = length_argument(tolerance, "tolerance");
}

LoadOptions load_options(const std::string& normals, bool normalize, bool split_nonmanifold, const std::string& surface,
                         const std::string& edge_plane) {
  LoadOptions options{.normals = parse_normal_source(normals), .normalize = normalize,
                      .split_nonmanifold = split_nonmanifold};
  const std::optional<SurfaceKind> kind = parse_enum<SurfaceKind>(surface);
  if (!kind) throw InputError("surface '" + surface + "': expected png1 or pn");
  const std::optional<EdgeNormal> plane = parse_enum<EdgeNormal>(edge_plane);
  if (!plane) throw InputError("edge_plane '" + edge_plane + "': expected corners or faces");
  options.surface = {.kind = *kind, .edge_normal = *plane};
  return options;
}

std::string with_keywords(const std::string& message) {
  return replaced(replaced(message, kSplitRemedy, "(split them with split_nonmanifold=True)"), kFileNormalsOption,
                  "normals=\"file\"");
}

}  // namespace geotrace::python
