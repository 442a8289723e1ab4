#include "fuzz_entries.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "geotrace/engine/check.h"
#include "geotrace/geotrace.h"
#include "geotrace/mesh/format.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/io.h"
#include "geotrace/mesh/stats.h"

namespace geotrace::fuzz {

namespace {

[[noreturn]] void fail(const std::string& what) { throw FuzzFailure(what); }

// ---------------------------------------------------------------------------------------------
// Readers

// What every reader's soup must satisfy, whether or not validate_soup accepts it.
void check_soup(const TriangleSoup& soup) {
  const std::size_t nt = soup.triangles.size();
  if (soup.triangle_polygon.size() != nt) fail("triangle_polygon has a size other than the triangle count");
  if (!soup.corner_normals.empty() && soup.corner_normals.size() != 3 * nt)
    fail("corner_normals has a size other than 3 x the triangle count");
  for (std::size_t t = 0; t < nt; ++t) {
    if (soup.triangle_polygon[t] >= soup.polygon_line.size()) fail("triangle_polygon out of range");
    if (t > 0 && soup.triangle_polygon[t] < soup.triangle_polygon[t - 1]) fail("triangle_polygon not in file order");
    for (const std::uint32_t v : soup.triangles[t])
      if (v >= soup.positions.size()) fail("the reader let through a vertex index out of range");
  }
}

// A model that make_model accepted: everything later stages read must be well formed.
void check_model(const Model& m, const TriangleSoup& soup) {
  m.mesh().validate();
  const std::size_t nf = m.mesh().face_count();
  if (nf != soup.triangles.size()) fail("the mesh has a face count other than the soup's");
  if (m.report().source_vertex.size() != m.mesh().vertex_count()) fail("source_vertex has the wrong size");
  for (std::size_t f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const Vertex v = m.mesh().corners(Face{std::uint32_t(f)})[i];
      if (m.report().source_vertex[v.idx()] != soup.triangles[f][i]) fail("a face lost its file corner order");
    }
  if (!std::isfinite(m.mean_edge_length()) || !(m.mean_edge_length() > 0.0)) fail("mean edge length not positive");
  if (m.normals().corner_count() != 3 * nf) fail("corner normals have the wrong size");
  for (std::size_t c = 0; c < 3 * nf; ++c) {
    const Vec3& n = m.normals().at(Face(std::uint32_t(c / 3)), int(c % 3));
    if (!is_finite(n) || std::abs(norm(n) - 1.0) > 1e-9) fail("a corner normal is not a finite unit vector");
  }
  if (m.surface().face_count() != nf) fail("the surface has a face count other than the mesh's");
  static constexpr std::array<std::array<double, 3>, 4> probes{
      {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}, {1.0 / 3, 1.0 / 3, 1.0 / 3}}};
  for (std::size_t f = 0; f < nf; ++f)
    for (const auto& l : probes) {
      const SurfaceSample s = m.surface().eval(Face{std::uint32_t(f)}, l);
      const std::string at = "face " + std::to_string(f) + " at " + format_point({l[0], l[1], l[2]});
      if (!is_finite(s.position) || !is_finite(s.du) || !is_finite(s.dv) || !is_finite(s.normal))
        fail("the surface is not finite at " + at);
      // At the corners too: a folded corner whose two edges are creases has both boundary
      // tangents on one crease line (a cusp), where the normal is the limit from inside.
      if (std::abs(norm(s.normal) - 1.0) > 1e-9)
        fail("the surface normal " + format_point(s.normal) + " is not a unit vector at " + at);
    }
}

void read(TriangleSoup (*parse)(std::string_view, const std::string&), const char* source, Bytes bytes) {
  TriangleSoup soup;
  try {
    soup = parse(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), source);
  } catch (const Error&) {
    return;
  }
  check_soup(soup);
  for (const bool split : {false, true}) {
    try {
      check_model(make_model(soup, LoadOptions{.split_nonmanifold = split}), soup);
      return;
    } catch (const TopologyError&) {
      continue;  // non-manifold: once more with split_nonmanifold (edges stay errors)
    } catch (const Error&) {
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Tracing

// Bytes consumed in order; zeros once they run out, so every input decodes.
class Decoder {
 public:
  explicit Decoder(Bytes bytes) : bytes_(bytes) {}
  std::uint8_t byte() { return pos_ < bytes_.size() ? bytes_[pos_++] : 0; }
  int signed_byte() { return static_cast<std::int8_t>(byte()); }
  std::uint32_t u16() {
    const std::uint32_t low = byte();  // (operands of | are unsequenced: gcc and clang differ)
    return low | std::uint32_t(byte()) << 8;
  }

 private:
  Bytes bytes_;
  std::size_t pos_ = 0;
};

// A small mesh from the bytes: a free soup on a coarse grid (so that coplanar, collinear and
// coincident corners are common), or a generator mesh with perturbed vertices. Layout: the kind
// (mod 7); for a soup the vertex count (3 + b mod 10), the triangle count (1 + b mod 16), a signed
// byte triple per vertex (/ 16) and an index triple (mod the vertex count) per triangle; for a
// generator its sizes (a byte each), the perturbation amplitude (mod 8, 0 first) and, unless 0, a
// signed byte triple per vertex. Every byte is read in its own statement: the order in which
// function arguments are evaluated differs between compilers.
TriangleSoup decode_soup(Decoder& in) {
  TriangleSoup soup;
  const int kind = in.byte() % 7;
  const int size1 = kind == 0 || kind == 1 || kind == 5 ? 0 : in.byte();
  const int size2 = kind == 2 || kind == 4 || kind == 6 ? in.byte() : 0;
  switch (kind) {
    case 0: {
      const std::size_t nv = 3 + in.byte() % 10, nt = 1 + in.byte() % 16;
      for (std::size_t v = 0; v < nv; ++v) {
        const double x = in.signed_byte() / 16.0, y = in.signed_byte() / 16.0, z = in.signed_byte() / 16.0;
        soup.positions.push_back({x, y, z});
      }
      for (std::size_t t = 0; t < nt; ++t) {
        const std::array<std::uint32_t, 3> tri{in.byte() % std::uint32_t(nv), in.byte() % std::uint32_t(nv),
                                               in.byte() % std::uint32_t(nv)};
        soup.add_polygon(tri, {}, 0);
      }
      return soup;
    }
    case 1: soup = make_icosphere(0); break;
    case 2: soup = make_disc(1 + size1 % 2, 3 + size2 % 6); break;
    case 3: soup = make_moebius(3 + size1 % 8, 0.3); break;
    case 4: soup = make_torus(3 + size1 % 4, 3 + size2 % 4, 1.0, 0.4); break;
    case 5: soup = make_rp2(); break;
    default: soup = make_hyperboloid(1 + size1 % 3, 3 + size2 % 5, 1.0, 1.0); break;
  }
  static constexpr std::array<double, 8> amplitude{0.0, 0.3, 0.1, 0.03, 0.01, 1e-3, 1e-6, 1e-9};
  const double a = amplitude[in.byte() % amplitude.size()];
  if (a > 0.0)
    for (Vec3& p : soup.positions) {
      const double x = in.signed_byte(), y = in.signed_byte(), z = in.signed_byte();
      p += (a / 128.0) * Vec3{x, y, z};
    }
  return soup;
}

// GEOTRACE_FUZZ_DUMP=PREFIX (replaying one input): the decoded mesh as PREFIX.obj, with the
// vertex normals when the input gave some, and the request as geotrace CLI options on stderr, so
// that a finding can be examined with the program (info, trace --tangents, --render), and every
// path traced, point by point, appended to PREFIX.path.txt (check_trace).
void dump_request(const TriangleSoup& soup, const std::vector<Vec3>& normals, const LoadOptions& load, const PathRequest& r) {
  const char* prefix = std::getenv("GEOTRACE_FUZZ_DUMP");
  if (!prefix || !*prefix) return;
  std::ofstream obj(std::string(prefix) + ".obj");
  obj.precision(17);
  for (const Vec3& p : soup.positions) obj << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (const Vec3& n : normals) obj << "vn " << n[0] << ' ' << n[1] << ' ' << n[2] << '\n';
  for (const auto& t : soup.triangles) {
    obj << 'f';
    for (const std::uint32_t v : t) obj << ' ' << v + 1 << (normals.empty() ? "" : "//" + std::to_string(v + 1));
    obj << '\n';
  }
  const TraceOptions& o = r.options;
  char step[32] = "auto";
  if (o.control != StepControl::automatic) std::snprintf(step, sizeof step, "%.17g", o.step.value);
  std::fprintf(stderr, "geotrace trace %s.obj --normals %s%s%s --surface %s --edge-plane %s --method %s --seed f:%u:%.17g,%.17g,%.17g "
                       "--dir %.17g,%.17g,%.17g --length %.17g --step %s%s --projection %s\n",
               prefix, load.normals == NormalSource::file ? "file" : "auto", load.normalize ? " --normalize" : "",
               load.split_nonmanifold ? " --split-nonmanifold" : "", load.surface.kind == SurfaceKind::pn ? "pn" : "png1",
               load.surface.edge_normal == EdgeNormal::faces ? "faces" : "corners",
               r.method == Method::straightest ? "straightest" : "png1", unsigned(r.start.face.idx()), r.start.bary[0],
               r.start.bary[1], r.start.bary[2], r.direction[0], r.direction[1], r.direction[2], o.length,
               step, o.adaptive ? " --adaptive" : "",
               o.projection == Projection::parametric ? "parametric" : "normal");
}

// The path contract (engine/check.h), with two exceptions for these meshes, degenerate on purpose
// (free soups with coincident and collinear corners, perturbed generator meshes): a degenerate
// ending is allowed (with its message), and M-hat need not lie near M (on meshes as coarse and as
// degenerate as these the feet on M legitimately wander: a foot 5e11 longest edges of its sliver
// face from its M-hat point was found in the first minutes of fuzzing).
GeodesicPath check_trace(const Model& m, const PathRequest& request, double diameter, double h) {
  GeodesicPath path = geotrace::trace(m, request.method, request.start, request.direction, request.options);
  if (const char* prefix = std::getenv("GEOTRACE_FUZZ_DUMP"); prefix && *prefix) {
    // One line per point: index, crossing (c) or step point (s), face, barycentrics, xyz, M-hat point.
    std::FILE* out = std::fopen((std::string(prefix) + ".path.txt").c_str(), "a");
    if (out) {
      std::fprintf(out, "# %s, %zu steps, %zu points\n", to_string(path.termination), path.steps, path.points.size());
      for (std::size_t k = 0; k < path.points.size(); ++k) {
        const PathPoint& q = path.points[k];
        std::fprintf(out, "%zu %c %u %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", k, q.crossing ? 'c' : 's',
                     unsigned(q.point.face.idx()), q.point.bary[0], q.point.bary[1], q.point.bary[2], q.xyz[0], q.xyz[1],
                     q.xyz[2], q.surface_xyz[0], q.surface_xyz[1], q.surface_xyz[2]);
      }
      std::fclose(out);
    }
  }
  const PathCheck check = check_path(m, path, {.request = request, .diameter = diameter, .allow_degenerate = true, .surface_near_mesh = false});
  if (check.ok()) return path;
  const TraceOptions& options = request.options;
  fail(check.summary() + " (" + to_string(path.termination) + " after " + std::to_string(path.steps) + " steps, " +
       std::to_string(path.points.size()) + " points, length " + format_number(options.length) + ", step " +
       (options.control == StepControl::automatic ? std::string("auto") : format_number(options.step.value)) +
       ", h " + format_number(h) + ")");
  return path;
}

}  // namespace

void read_obj(Bytes bytes) { read(parse_obj, "fuzz.obj", bytes); }
void read_ply(Bytes bytes) { read(parse_ply, "fuzz.ply", bytes); }
void read_off(Bytes bytes) { read(parse_off, "fuzz.off", bytes); }

// The bytes, in order (missing ones read as 0): flags (bit 0 straightest, 1 adaptive, 2 parametric
// projection, 3 face-normal edge planes, 4 NormalSource::file, 5 normalize, 6 split_nonmanifold,
// 7 plain PN); the mesh (decode_soup); the scale exponent (signed, mod 21); the normals (mod 3:
// the generator's, none, or a signed byte triple per vertex); the seed face (16 bits, mod the
// face count), its kind (mod 3: vertex, edge, interior) and corner (mod 3), then one byte (edge
// parameter) or three (interior weights); the length (h (1 + b mod 64) / 8); the step (h 2^-(b
// mod 6)); the direction (odd: an angle byte, b 360 / 256 degrees; even: a signed byte triple);
// extras (bit 0 the automatic step instead of the fixed one and adaptive, bit 1 tangents, bit 2
// the path continued from its end: end_surface_point along end_tangent, which is never bad input,
// for the same length, and checked too). Inputs from before the extras byte read it as 0.
void trace(Bytes bytes) {
  Decoder in(bytes);
  const std::uint8_t flags = in.byte();
  TriangleSoup soup = decode_soup(in);
  const double scale = std::ldexp(1.0, in.signed_byte() % 21);  // 2^-20 .. 2^20
  for (Vec3& p : soup.positions) p *= scale;

  // Vertex normals: the generator's exact ones, none (Voronoi) or from the bytes (zeros allowed).
  std::vector<Vec3> normals;
  const int normal_kind = in.byte() % 3;
  if (normal_kind == 0 && !soup.corner_normals.empty()) {
    normals.resize(soup.positions.size());
    for (std::size_t t = 0; t < soup.triangles.size(); ++t)
      for (int i = 0; i < 3; ++i) normals[soup.triangles[t][i]] = soup.corner_normals[3 * t + i];
  } else if (normal_kind == 2) {
    for (std::size_t v = 0; v < soup.positions.size(); ++v) {
      const double x = in.signed_byte(), y = in.signed_byte(), z = in.signed_byte();
      normals.push_back({x, y, z});
    }
  }
  LoadOptions load;
  load.normals = flags & 0x10 ? NormalSource::file : NormalSource::automatic;
  load.normalize = flags & 0x20;
  load.split_nonmanifold = flags & 0x40;
  load.surface.kind = flags & 0x80 ? SurfaceKind::pn : SurfaceKind::png1;
  load.surface.edge_normal = flags & 0x08 ? EdgeNormal::faces : EdgeNormal::corners;
  std::optional<Model> loaded;
  try {
    loaded.emplace(model_from_arrays(soup.positions, soup.triangles, normals, load));
  } catch (const Error&) {
    return;
  }
  const Model& model = *loaded;
  check_model(model, soup);

  const std::size_t nf = model.mesh().face_count();
  SurfacePoint seed{Face{in.u16() % std::uint32_t(nf)}, {0.0, 0.0, 0.0}};
  const int seed_kind = in.byte() % 3;
  const int corner = in.byte() % 3;
  if (seed_kind == 0) {
    seed.bary[corner] = 1.0;
  } else if (seed_kind == 1) {
    const double t = in.byte() / 255.0;
    seed.bary[corner] = 1.0 - t;
    seed.bary[(corner + 1) % 3] = t;
  } else {
    const double a = 1 + in.byte(), b = 1 + in.byte(), c = 1 + in.byte();
    seed.bary = {a / (a + b + c), b / (a + b + c), 1.0 - a / (a + b + c) - b / (a + b + c)};
  }

  const MeshStats stats = compute_stats(model.mesh());
  const double diagonal = norm(stats.bbox_max - stats.bbox_min), h = model.mean_edge_length();
  const Method method = flags & 0x01 ? Method::straightest : Method::png1;
  TraceOptions options;
  options.length = h * (1 + in.byte() % 64) / 8.0;  // up to 8 h
  options.step = Step::absolute(std::ldexp(h, -(in.byte() % 6)));   // h .. h / 32: at most 256 steps
  options.control = StepControl::fixed;
  options.adaptive = flags & 0x02;
  options.projection = flags & 0x04 ? Projection::parametric : Projection::normal;
  const std::uint8_t direction_kind = in.byte();
  try {
    Vec3 direction;
    if (direction_kind & 1) {
      direction = direction_at_angle(model, seed, in.byte() * (360.0 / 256.0));
    } else {
      const double x = in.signed_byte(), y = in.signed_byte(), z = in.signed_byte();
      direction = Vec3{x, y, z};
    }
    const std::uint8_t extras = in.byte();
    if (extras & 1) options.control = StepControl::automatic, options.adaptive = false;
    options.tangents = extras & 2;
    dump_request(soup, normals, load, {method, seed, direction, options});
    const GeodesicPath path = check_trace(model, {method, seed, direction, options}, diagonal, h);
    if (!(extras & 4)) return;
    try {
      check_trace(model, {method, path.end_surface_point, path.end_tangent, options}, diagonal, h);
    } catch (const Error& e) {
      fail(std::string("the path's end state is refused as a start: ") + e.what());
    }
  } catch (const Error&) {
    // A direction along the normal or not finite (direction_at_angle where the reference edge is
    // normal to the surface) is an input error.
  }
}

}  // namespace geotrace::fuzz
