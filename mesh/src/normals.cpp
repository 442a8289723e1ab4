#include "geotrace/mesh/normals.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/normal_fit.h"
#include "huge_pages.h"

namespace geotrace {

std::vector<double> mixed_voronoi_corner_areas(const HalfedgeMesh& mesh) {
  const std::size_t nf = mesh.face_count();
  std::vector<double> areas = detail::huge_vector<double>(3 * nf);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const auto& c = mesh.corners(Face(std::uint32_t(f)));
      const Vec3 x[3] = {mesh.position(c[0]), mesh.position(c[1]), mesh.position(c[2])};
      const double area = 0.5 * norm(cross(x[1] - x[0], x[2] - x[0]));
      int obtuse = -1;
      double cot[3];
      for (int i = 0; i < 3; ++i) {
        const Vec3 e1 = x[(i + 1) % 3] - x[i], e2 = x[(i + 2) % 3] - x[i];
        if (dot(e1, e2) < 0.0) obtuse = i;
        cot[i] = dot(e1, e2) / norm(cross(e1, e2));
      }
      for (int i = 0; i < 3; ++i) {
        double a;
        if (obtuse < 0) {
          const int j = (i + 1) % 3, k = (i + 2) % 3;
          a = (norm2(x[i] - x[j]) * cot[k] + norm2(x[i] - x[k]) * cot[j]) / 8.0;
        } else {
          a = obtuse == i ? area / 2.0 : area / 4.0;
        }
        areas[3 * f + i] = a;
      }
    }
  });
  return areas;
}

namespace {

// The direction of a file normal, whatever its length: |n|^2 of a finite normal may overflow
// (1e200) or underflow (1e-200), so scale by its largest component first. Zero stays zero.
Vec3 direction(const Vec3& n) {
  const double m = std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)});
  return m > 0.0 ? normalize(n / m) : Vec3{};
}

bool all_corners_have_normals(std::span<const Vec3> file_normals, std::size_t corners) {
  return file_normals.size() == corners &&
         std::all_of(file_normals.begin(), file_normals.end(), [](const Vec3& n) { return n != Vec3{}; });
}

// True if at every vertex all corners carry parallel file normals (either sign): true vertex
// normals, not per-face (faceted) ones.
bool normals_are_per_vertex(const HalfedgeMesh& mesh, std::span<const Vec3> file_normals) {
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    Vec3 first;
    for (const Dart d : mesh.faces_around(Vertex{std::uint32_t(v)})) {
      const Vec3 n = direction(file_normals[3 * mesh.face(d.h).idx() + mesh.corner_index(d.h)]);
      if (first == Vec3{})
        first = n;
      else if (norm(cross(first, n)) > 1e-6)
        return false;
    }
  }
  return true;
}

// The source to use (automatic resolved); throws InputError when file normals are asked for
// and some corner has none.
NormalSource resolve_source(const HalfedgeMesh& mesh, std::span<const Vec3> file_normals, NormalSource source,
                            const std::string& source_name) {
  const std::size_t nf = mesh.face_count();
  if (source == NormalSource::automatic)
    source = all_corners_have_normals(file_normals, 3 * nf) && normals_are_per_vertex(mesh, file_normals)
                 ? NormalSource::file
                 : NormalSource::fitted;
  if (source == NormalSource::file && !all_corners_have_normals(file_normals, 3 * nf)) {
    if (file_normals.empty()) throw InputError(source_name + ": " + std::string(kFileNormalsOption) + ", but the file has no normals");
    for (std::size_t c = 0; c < 3 * nf; ++c)
      if (!(c < file_normals.size() && file_normals[c] != Vec3{}))
        throw InputError(source_name + ": " + std::string(kFileNormalsOption) + ", but face " + std::to_string(c / 3) +
                         " corner " +
                         std::to_string(c % 3) + " (vertex " +
                         std::to_string(mesh.corners(Face(std::uint32_t(c / 3)))[c % 3].idx()) +
                         ") has no normal in the file");
  }
  return source;
}

// The fan's reference normal R of v (in its start face's sense): the area-weighted sum of
// sigma * n_f, sigma = -1 for faces wound against the start face; and whether the fan cancels
// (|R| tiny against its area), where it gives no vertex normal.
struct FanReference {
  Vec3 sum;
  bool degenerate = false;
};

FanReference fan_reference(const HalfedgeMesh& mesh, Vertex v, const std::vector<double>& areas) {
  FanReference r;
  double area_sum = 0.0;
  for (const Dart d : mesh.faces_around(v)) {
    const Face f = mesh.face(d.h);
    const double a = areas[3 * f.idx() + mesh.corner_index(d.h)];
    r.sum += (d.flipped ? -a : a) * mesh.face_normal(f);
    area_sum += a;
  }
  r.degenerate = !(norm(r.sum) > 1e-12 * area_sum);
  return r;
}

// Calls emit(c, n) with the normal n of each corner c of v: the vertex normal (`fitted`, if not
// zero, else the Voronoi average R / |R|) times sigma, or the file's oriented like the fan.
// Returns whether the fan cancels.
template <class Emit>
bool vertex_corner_normals(const HalfedgeMesh& mesh, Vertex v, const std::vector<double>& areas,
                           std::span<const Vec3> file_normals, NormalSource source, const Vec3& fitted, Emit&& emit) {
  // A fitted normal needs no reference: its fan was not degenerate (fitted_vertex_normals skips
  // those) and it is already oriented like the fan.
  const bool use_fit = fitted != Vec3{};
  const FanReference reference = use_fit ? FanReference{} : fan_reference(mesh, v, areas);
  const bool degenerate = reference.degenerate;
  const Vec3 vertex_normal = use_fit ? fitted : normalize(reference.sum);
  for (const Dart d : mesh.faces_around(v)) {
    const Face f = mesh.face(d.h);
    const std::size_t c = 3 * f.idx() + mesh.corner_index(d.h);
    const double sigma = d.flipped ? -1.0 : 1.0;
    Vec3 n;
    if (source != NormalSource::file) {
      n = degenerate ? mesh.face_normal(f) : sigma * vertex_normal;
    } else {
      n = direction(file_normals[c]);
      // Orient like the fan (like the face itself where the fan gives no direction).
      const double agree = degenerate ? dot(n, mesh.face_normal(f)) : sigma * dot(n, reference.sum);
      if (agree < 0.0) n = -n;
    }
    emit(c, n);
  }
  return degenerate;
}

// The fitted normal of every vertex, in its fan's sense (normal_fit.h); zero where the fit does
// not hold or the fan cancels, each such vertex counted in `fallbacks` by reason.
std::vector<Vec3> fitted_vertex_normals(const HalfedgeMesh& mesh, const std::vector<double>& areas,
                                        std::array<std::size_t, fit_fallback_reasons>& fallbacks) {
  const std::size_t nv = mesh.vertex_count();
  std::vector<Vec3> fitted(nv);
  std::vector<FitFallback> why(nv, FitFallback::none);
  const VertexRings rings(mesh);
  tbb::enumerable_thread_specific<NormalFitter> fitters([&] { return NormalFitter(mesh, rings); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const tbb::blocked_range<std::size_t>& r) {
    NormalFitter& fitter = fitters.local();
    for (std::size_t vi = r.begin(); vi != r.end(); ++vi) {
      const Vertex v{std::uint32_t(vi)};
      if (!mesh.is_referenced(v)) continue;
      const FanReference reference = fan_reference(mesh, v, areas);
      if (reference.degenerate) continue;  // counted as the Voronoi normals' fallback corners
      if (const std::optional<Vec3> n = fitter.fit(v, normalize(reference.sum), why[vi])) fitted[vi] = *n;
    }
  });
  for (const FitFallback w : why) ++fallbacks[std::size_t(w)];
  fallbacks[std::size_t(FitFallback::none)] = 0;
  return fitted;
}

// Equal in every bit (so -0.0 and 0.0 differ): a corner shares its vertex's entry only when
// reading it there changes nothing.
bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<std::uint64_t>(a.x) == std::bit_cast<std::uint64_t>(b.x) &&
         std::bit_cast<std::uint64_t>(a.y) == std::bit_cast<std::uint64_t>(b.y) &&
         std::bit_cast<std::uint64_t>(a.z) == std::bit_cast<std::uint64_t>(b.z);
}

struct NormalInputs {
  const HalfedgeMesh& mesh;
  std::vector<double> areas;
  std::span<const Vec3> file_normals;
  NormalSource source;
  std::vector<Vec3> fitted;  // per vertex with NormalSource::fitted, else empty

  const Vec3& fitted_at(Vertex v) const {
    static const Vec3 none{};
    return fitted.empty() ? none : fitted[v.idx()];
  }
};

// First pass, per vertex: its entry (the first corner's normal) and the corners that share it;
// returns how many corners differ from it. Sets `degenerate` when the fan cancels.
std::uint32_t share_vertex_normal(const NormalInputs& in, Vertex v, CornerNormals& out, bool& degenerate) {
  std::uint32_t differing = 0;
  bool first = true;
  degenerate = vertex_corner_normals(in.mesh, v, in.areas, in.file_normals, in.source, in.fitted_at(v), [&](std::size_t c, const Vec3& n) {
    if (first) out.values[v.idx()] = n, first = false;
    if (same_bits(n, out.values[v.idx()]))
      out.index[c] = v.idx();
    else
      ++differing;
  });
  return differing;
}

// Second pass, for a vertex with differing corners: their normals from values[slot] on, in fan
// order (the same order and values as the first pass computed).
void store_differing_corners(const NormalInputs& in, Vertex v, std::uint32_t slot, CornerNormals& out) {
  vertex_corner_normals(in.mesh, v, in.areas, in.file_normals, in.source, in.fitted_at(v), [&](std::size_t c, const Vec3& n) {
    if (same_bits(n, out.values[v.idx()])) return;
    out.values[slot] = n;
    out.index[c] = slot++;
  });
}

}  // namespace

CornerNormals compute_corner_normals(const HalfedgeMesh& mesh, std::span<const Vec3> file_normals,
                                     NormalSource source, const std::string& source_name) {
  CornerNormals out;
  out.source = resolve_source(mesh, file_normals, source, source_name);
  NormalInputs in{mesh, mixed_voronoi_corner_areas(mesh), file_normals, out.source, {}};
  if (out.source == NormalSource::fitted) in.fitted = fitted_vertex_normals(mesh, in.areas, out.fit_fallbacks);
  const std::size_t nv = mesh.vertex_count();
  out.index = detail::huge_vector<std::uint32_t>(3 * mesh.face_count());
  out.values = detail::huge_vector<Vec3>(nv);
  std::vector<std::uint32_t> differing(nv, 0);
  std::vector<std::uint8_t> fallback(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      bool degenerate = false;
      differing[v] = share_vertex_normal(in, Vertex{std::uint32_t(v)}, out, degenerate);
      fallback[v] = degenerate && out.source != NormalSource::file;
    }
  });
  // Each vertex's differing corners get consecutive entries after the per-vertex ones, vertex by
  // vertex: the same layout for any thread count.
  std::vector<std::uint32_t> first_slot(nv);
  std::size_t slots = nv;
  for (std::size_t v = 0; v < nv; ++v) first_slot[v] = std::uint32_t(slots), slots += differing[v];
  if (slots > std::numeric_limits<std::uint32_t>::max())
    throw InputError(source_name + ": too many distinct corner normals (" + std::to_string(slots) + ")");
  out.values.resize(slots);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v)
      if (differing[v] > 0) store_differing_corners(in, Vertex{std::uint32_t(v)}, first_slot[v], out);
  });
  for (std::size_t v = 0; v < nv; ++v)
    if (fallback[v])
      for ([[maybe_unused]] const Dart d : mesh.faces_around(Vertex(std::uint32_t(v)))) ++out.fallback_corners;
  out.face_corners = mesh.face_corners();
  if (slots == nv) std::vector<std::uint32_t>().swap(out.index);  // every corner is its vertex's: index[c] = its vertex
  return out;
}

}  // namespace geotrace
