#include "geotrace/surface/normal_repair.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <vector>

namespace geotrace {

const char* to_string(RepairReason why) noexcept {
  switch (why) {
    case RepairReason::folded_corner: return "folded_corner";
    case RepairReason::grazing_corner: return "grazing_corner";
    case RepairReason::folded_patch: return "folded_patch";
    case RepairReason::tilted_patch: return "tilted_patch";
  }
  return "?";
}

namespace {

double cos_degrees(double d) { return std::cos(d * std::numbers::pi / 180.0); }

const double kCornerMin = cos_degrees(repair_corner_max_degrees);
const double kPatchMin = cos_degrees(repair_patch_max_degrees);
// Samples per edge of the patch check's barycentric grid (its corners left out: M-hat's normal
// there is the corner normal, which the corner criterion has checked).
constexpr int kGrid = 12;
// A patch whose coarse samples all keep the normal within 60 degrees of the face's and the
// relative Jacobian above 1/4 passes without the fine ones: 15 degrees from the criterion.
const double kCoarsePassCos = cos_degrees(60.0);
constexpr double kCoarsePassJacobian = 0.25;
// Rounds of raising levels before every corner of a face still failing goes flat at once.
constexpr std::size_t kMaxRounds = 64;

// A face with a normal: zero-area faces have none (HalfedgeMesh::face_normal gives zero) and
// take part in no criterion.
bool has_normal(const Vec3& n) { return norm2(n) > 0.5; }

// Vertex v's fan, in rotation order: per face its dart, corner, sign sigma (-1 where the face
// winds against the fan), normal m in the fan's sense, its corner angle at v, and the unit
// direction of the edge it shares with the next face of the fan (from v; for the last face of
// an open fan, a boundary edge, unused).
struct FanFace {
  Face face;
  int corner = 0;
  double sigma = 1.0;
  Vec3 m;
  double angle = 0.0;
  Vec3 next_edge;
};

struct Fan {
  std::vector<FanFace> faces;
  bool closed = true;
};

void gather_fan(const HalfedgeMesh& mesh, Vertex v, Fan& fan) {
  fan.faces.clear();
  fan.closed = !mesh.is_boundary(v);
  const Vec3& x = mesh.position(v);
  for (const Dart d : mesh.faces_around(v)) {
    FanFace ff;
    ff.face = mesh.face(d.h);
    ff.corner = mesh.corner_index(d.h);
    ff.sigma = d.flipped ? -1.0 : 1.0;
    ff.m = ff.sigma * mesh.face_normal(ff.face);
    const Vec3 e1 = mesh.position(mesh.tip(d.h)) - x, e2 = mesh.position(mesh.tail(mesh.prev(d.h))) - x;
    ff.angle = std::atan2(norm(cross(e1, e2)), dot(e1, e2));
    // The rotation crosses prev(h)'s edge walking with the face, h's own walking against it.
    ff.next_edge = normalize(d.flipped ? e1 : e2);
    fan.faces.push_back(ff);
  }
}

// The corner normals of v in the fan's sense, one per fan face.
void fan_normals(const CornerNormals& normals, const Fan& fan, std::vector<Vec3>& out) {
  out.clear();
  for (const FanFace& ff : fan.faces) out.push_back(ff.sigma * normals.at(ff.face, ff.corner));
}

// The corner criterion for corner normal n of a face with normal m (both in one sense): 0 if it
// passes (or the face has no normal), 1 if it grazes the face, 2 if it is on the back of it.
int corner_fault(const Vec3& n, const Vec3& m) {
  if (!has_normal(m)) return 0;
  const double c = dot(n, m);
  return !(c > 0.0) ? 2 : !(c >= kCornerMin) ? 1 : 0;
}

// The corner criterion at v for fan-sense normals n.
bool corners_pass(const Fan& fan, const std::vector<Vec3>& n) {
  for (std::size_t i = 0; i < fan.faces.size(); ++i)
    if (corner_fault(n[i], fan.faces[i].m)) return false;
  return true;
}

// Sector normal of fan faces [first, last] (indices mod the fan size): their angle-weighted
// normal, made perpendicular to the cut edges that bound the sector (`before`, `after`; null
// where the sector is not bounded by a cut).
Vec3 sector_normal(const Fan& fan, std::size_t first, std::size_t count, const Vec3* before, const Vec3* after) {
  const std::size_t k = fan.faces.size();
  Vec3 a;
  for (std::size_t j = 0; j < count; ++j) {
    const FanFace& ff = fan.faces[(first + j) % k];
    a += ff.angle * ff.m;
  }
  a = normalize(a);
  if (!has_normal(a)) return a;
  const Vec3* u[2] = {before, after};
  Vec3 basis[2];
  int dims = 0;
  for (const Vec3* e : u) {
    if (!e || !has_normal(*e)) continue;
    Vec3 w = *e;
    for (int b = 0; b < dims; ++b) w = w - dot(w, basis[b]) * basis[b];
    // Both cut edges of a sliver bound it, however thin: only an edge on the line of the other
    // (a straight ridge through v) adds no constraint of its own.
    if (norm(w) > 1e-9) basis[dims++] = normalize(w);
  }
  Vec3 n;
  if (dims == 2) {
    n = normalize(cross(basis[0], basis[1]));
    if (dot(n, a) < 0.0) n = -n;
  } else {
    n = a;
    for (int b = 0; b < dims; ++b) n = n - dot(n, basis[b]) * basis[b];
    n = normalize(n);
  }
  return has_normal(n) ? n : a;
}

// The axis of the narrowest cone about the fan's face normals (their smallest enclosing cap on
// the sphere), which minimises the largest angle to a face: Badoiu and Clarkson's iteration for
// the smallest enclosing ball, from the angle-weighted normal, each step moving toward the face
// normal furthest from it by a shrinking fraction; 64 steps settle it to about a degree.
Vec3 cone_axis(const Fan& fan) {
  Vec3 c = sector_normal(fan, 0, fan.faces.size(), nullptr, nullptr);
  if (!has_normal(c)) return c;
  for (int it = 0; it < 64; ++it) {
    const FanFace* worst = nullptr;
    for (const FanFace& ff : fan.faces)
      if (has_normal(ff.m) && (!worst || dot(ff.m, c) < dot(worst->m, c))) worst = &ff;
    if (!worst) break;
    const Vec3 next = normalize(c + (worst->m - c) / double(it + 2));
    if (!has_normal(next)) break;
    c = next;
  }
  return c;
}

// The fan-sense normals of v at `level` (normal_repair.h) from its original ones.
void level_normals(const Fan& fan, const std::vector<Vec3>& original, int level, std::vector<Vec3>& out) {
  const std::size_t k = fan.faces.size();
  out.assign(original.begin(), original.end());
  if (level == 0 || k == 0) return;
  if (level <= repair_blend_levels) {
    const Vec3 a = cone_axis(fan);
    if (!has_normal(a)) return;
    const double t = double(level) / repair_blend_levels;
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3 n = normalize((1.0 - t) * original[i] + t * a);
      if (has_normal(n)) out[i] = n;
    }
    return;
  }
  if (level >= repair_max_level) {
    for (std::size_t i = 0; i < k; ++i)
      if (has_normal(fan.faces[i].m)) out[i] = fan.faces[i].m;
    return;
  }
  // Cut where consecutive faces meet at more than the level's angle: 60 then 30 degrees.
  const double min_cos = cos_degrees(level == 5 ? 60.0 : 30.0);
  const std::size_t edges = fan.closed ? k : k - 1;  // edge i lies between faces i and i + 1
  std::vector<std::size_t> cuts;
  for (std::size_t i = 0; i < edges; ++i) {
    const Vec3 &m0 = fan.faces[i].m, &m1 = fan.faces[(i + 1) % k].m;
    if (has_normal(m0) && has_normal(m1) && dot(m0, m1) < min_cos) cuts.push_back(i);
  }
  // A closed fan cut once is still one sector; give it the one-ring's normal.
  if (cuts.empty() || (fan.closed && cuts.size() == 1)) {
    const Vec3 a = sector_normal(fan, 0, k, nullptr, nullptr);
    if (has_normal(a))
      for (std::size_t i = 0; i < k; ++i) out[i] = a;
    return;
  }
  // Sectors run from the face after one cut to the face of the next cut (an open fan also from
  // its first face to the first cut and from the last cut to its last face).
  const auto fill = [&](std::size_t first, std::size_t count, const Vec3* before, const Vec3* after) {
    const Vec3 n = sector_normal(fan, first, count, before, after);
    if (!has_normal(n)) return;
    for (std::size_t j = 0; j < count; ++j) out[(first + j) % k] = n;
  };
  if (fan.closed) {
    for (std::size_t c = 0; c < cuts.size(); ++c) {
      const std::size_t from = cuts[c], to = cuts[(c + 1) % cuts.size()];
      const std::size_t first = (from + 1) % k, count = (to + k - from - 1) % k + 1;
      fill(first, count, &fan.faces[from].next_edge, &fan.faces[to].next_edge);
    }
  } else {
    std::size_t first = 0;
    const Vec3* before = nullptr;
    for (const std::size_t c : cuts) {
      fill(first, c - first + 1, before, &fan.faces[c].next_edge);
      first = c + 1;
      before = &fan.faces[c].next_edge;
    }
    fill(first, k - first, before, nullptr);
  }
}

// What the repair keeps per vertex it touched.
struct Touched {
  std::vector<Vec3> original;  // fan-sense corner normals as chosen
  int level = 0;
  RepairReason reason = RepairReason::grazing_corner;
};

// Writes v's fan-sense normals into `normals`, keeping its layout (normals.h): the start face's
// corner normal in values[v], corners equal to it reading that, the others new entries.
void store(const HalfedgeMesh& mesh, CornerNormals& normals, Vertex v, const Fan& fan, const std::vector<Vec3>& n) {
  if (fan.faces.empty()) return;
  const auto slot = [&](const FanFace& ff) { return 3 * std::size_t(ff.face.idx()) + std::size_t(ff.corner); };
  const Vec3 first = fan.faces[0].sigma * n[0];
  normals.values[v.idx()] = first;
  bool all_first = true;
  for (std::size_t i = 0; i < fan.faces.size(); ++i) all_first = all_first && fan.faces[i].sigma * n[i] == first;
  if (normals.index.empty()) {
    if (all_first) return;
    const auto corners = mesh.face_corners();
    normals.index.resize(3 * corners.size());
    for (std::size_t f = 0; f < corners.size(); ++f)
      for (int i = 0; i < 3; ++i) normals.index[3 * f + std::size_t(i)] = corners[f][std::size_t(i)].idx();
  }
  for (std::size_t i = 0; i < fan.faces.size(); ++i) {
    const Vec3 c = fan.faces[i].sigma * n[i];
    if (c == first) {
      normals.index[slot(fan.faces[i])] = v.idx();
    } else {
      normals.index[slot(fan.faces[i])] = std::uint32_t(normals.values.size());
      normals.values.push_back(c);
    }
  }
}

}  // namespace

namespace {

// patch_is_valid() for face f with normal nf.
bool patch_valid(const HalfedgeMesh& mesh, const CornerNormals& normals, const Png1Surface& surface, Face f,
                 const Vec3& nf, RepairReason& why, bool& sampled) {
  sampled = false;
  if (!has_normal(nf)) return true;
  if (!(surface.is_crease(f, 0) || surface.is_crease(f, 1) || surface.is_crease(f, 2))) {
    // The risk: the largest tilt of a corner normal (its sine) times the face's aspect (its
    // longest edge over the altitude on it), which bounds the slope of the patch's control net
    // over the face plane up to a constant.
    const auto& cv = mesh.corners(f);
    const Vec3 p[3] = {mesh.position(cv[0]), mesh.position(cv[1]), mesh.position(cv[2])};
    const double longest2 = std::max({norm2(p[1] - p[0]), norm2(p[2] - p[1]), norm2(p[0] - p[2])});
    double tilt = 0.0;
    for (int i = 0; i < 3; ++i) {
      const Vec3& n = normals.at(f, i);
      tilt = std::max(tilt, dot(n, nf) > 0.0 ? norm(cross(n, nf)) : 1.0);
    }
    if (tilt * longest2 <= repair_sample_above_risk * norm(cross(p[1] - p[0], p[2] - p[0]))) return true;
  }
  sampled = true;
  const double orientation = mesh.flipped(f) ? -1.0 : 1.0;
  // The samples' smallest normal cosine and relative Jacobian (that of the unit chart vectors).
  double least_cos = 1.0, least_jacobian = 1.0;
  const auto sample = [&](double l1, double l2) {
    const SurfaceSample s = surface.eval(f, {1.0 - l1 - l2, l1, l2});
    const double jacobian = orientation * dot(cross(s.du, s.dv), nf) / (norm(s.du) * norm(s.dv));
    least_jacobian = std::min(least_jacobian, std::isnan(jacobian) ? -1.0 : jacobian);
    least_cos = std::min(least_cos, std::isnan(s.normal.x) ? -1.0 : dot(s.normal, nf));
  };
  // A uniform grid of `n` per edge, then rays from each corner graded toward it (M-hat's normal
  // turns fastest there, and a fold next to a corner can be a sliver of the patch).
  const auto samples = [&](int n, double from, double factor, int rays) {
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        if (!((i == 0 && j == 0) || i == n || j == n)) sample(double(i) / n, double(j) / n);  // not the corners
    for (int a = 0; a < 3; ++a)
      for (double s = from; s < 0.3; s *= factor)
        for (int k = 0; k <= rays; ++k) {
          std::array<double, 3> l{};
          l[std::size_t(a)] = 1.0 - s;
          l[std::size_t((a + 1) % 3)] = s * k / rays;
          l[std::size_t((a + 2) % 3)] = s * (rays - k) / rays;
          sample(l[1], l[2]);
        }
  };
  // A coarse pass (52 samples) settles the patches far from the criterion; the others get the
  // fine one (178 more): the patch criterion is judged on the fine samples.
  samples(6, 1.0 / 64, 4.0, 2);
  if (least_cos >= kCoarsePassCos && least_jacobian >= kCoarsePassJacobian) return true;
  samples(kGrid, 1.0 / 256, 2.0, 4);
  if (!(least_jacobian > 0.0)) return why = RepairReason::folded_patch, false;
  if (!(least_cos >= kPatchMin)) return why = RepairReason::tilted_patch, false;
  return true;
}

}  // namespace

bool patch_is_valid(const HalfedgeMesh& mesh, const CornerNormals& normals, const Png1Surface& surface, Face f,
                    RepairReason& why, bool& sampled) {
  return patch_valid(mesh, normals, surface, f, mesh.face_normal(f), why, sampled);
}

Png1Surface repair_normals(const HalfedgeMesh& mesh, CornerNormals& normals, const SurfaceOptions& options,
                           NormalRepairReport& report) {
  report = NormalRepairReport{};
  report.applied = true;
  Png1Surface surface(mesh, normals, options);
  report.folded_corners_before = surface.folded_corners();
  const std::size_t nv = mesh.vertex_count(), nf = mesh.face_count();

  // Both criteria on every face, in one parallel pass: the corner criterion on each corner
  // (corner_bits, 2 bits a corner: its corner_fault), the patch criterion on the patches at risk.
  std::vector<std::uint8_t> corner_bits(nf, 0), patch_fail(nf, 0);  // patch_fail: 1 + RepairReason
  tbb::enumerable_thread_specific<std::size_t> checked(0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t fi = r.begin(); fi != r.end(); ++fi) {
      const Face f{std::uint32_t(fi)};
      const Vec3 nf_f = mesh.face_normal(f);
      for (int i = 0; i < 3; ++i) corner_bits[fi] |= std::uint8_t(corner_fault(normals.at(f, i), nf_f) << (2 * i));
      RepairReason why{};
      bool sampled = false;
      if (!patch_valid(mesh, normals, surface, f, nf_f, why, sampled)) patch_fail[fi] = std::uint8_t(1 + int(why));
      checked.local() += sampled;
    }
  });
  // A vertex fails the corner criterion where any of its corners does (2: one folds), in
  // vertex order.
  std::vector<std::uint8_t> corner_fail(nv, 0);
  for (std::size_t fi = 0; fi < nf; ++fi)
    for (int i = 0; corner_bits[fi] && i < 3; ++i) {
      std::uint8_t& worst = corner_fail[mesh.corners(Face(std::uint32_t(fi)))[std::size_t(i)].idx()];
      worst = std::max(worst, std::uint8_t((corner_bits[fi] >> (2 * i)) & 3u));
    }
  for (const std::size_t c : checked) report.patches_checked += c;
  std::vector<Face> failing;
  for (std::size_t f = 0; f < nf; ++f)
    if (patch_fail[f]) failing.push_back(Face(std::uint32_t(f))), ++report.invalid_patches_before;

  std::unordered_map<std::uint32_t, Touched> touched;
  Fan fan;
  std::vector<Vec3> n;
  // Raises v to at least `level` (or one above its level), then to the first level whose
  // corners pass, and stores its normals; returns false if it is flat already.
  const auto raise = [&](Vertex v, int level, RepairReason reason) {
    gather_fan(mesh, v, fan);
    auto [it, fresh] = touched.try_emplace(v.idx());
    Touched& t = it->second;
    if (fresh) {
      fan_normals(normals, fan, t.original);
      t.reason = reason;
    }
    if (!fresh && t.level >= repair_max_level) return false;
    int l = std::max(level, fresh ? 1 : t.level + 1);
    for (; l < repair_max_level; ++l) {
      level_normals(fan, t.original, l, n);
      if (corners_pass(fan, n)) break;
    }
    if (l >= repair_max_level) level_normals(fan, t.original, l = repair_max_level, n);
    t.level = l;
    store(mesh, normals, v, fan, n);
    return true;
  };

  std::vector<Vertex> changed;
  for (std::size_t v = 0; v < nv; ++v)
    if (corner_fail[v])
      raise(Vertex(std::uint32_t(v)), 1, corner_fail[v] == 2 ? RepairReason::folded_corner : RepairReason::grazing_corner),
          changed.push_back(Vertex(std::uint32_t(v)));
  // A failing patch raises its worst corner's vertex (the corner normal furthest from the face;
  // the lowest vertex index on a tie), or, past kMaxRounds, all three to flat.
  const auto raise_for = [&](Face f, RepairReason why, bool all) {
    const Vec3 face_n = mesh.face_normal(f);
    int order[3] = {0, 1, 2};
    double c[3];
    for (int i = 0; i < 3; ++i) c[i] = dot(normals.at(f, i), face_n);
    const auto& cv = mesh.corners(f);
    std::sort(order, order + 3, [&](int a, int b) { return c[a] != c[b] ? c[a] < c[b] : cv[a] < cv[b]; });
    for (const int i : order) {
      if (raise(cv[i], all ? repair_max_level : 1, why)) {
        changed.push_back(cv[i]);
        if (!all) return;
      }
    }
  };
  // Faces at a vertex changed for its corners are checked again after the rebuild; the others
  // raise a vertex now.
  for (const Face f : failing) {
    const auto& cv = mesh.corners(f);
    if (std::none_of(cv.begin(), cv.end(), [&](Vertex v) { return corner_fail[v.idx()] != 0; }))
      raise_for(f, RepairReason(patch_fail[f.idx()] - 1), false);
  }

  std::vector<Face> faces;
  for (std::size_t round = 0; !changed.empty(); ++round) {
    report.rounds = round + 1;
    faces.clear();
    std::sort(changed.begin(), changed.end());
    changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
    for (const Vertex v : changed)
      for (const Dart d : mesh.faces_around(v)) faces.push_back(mesh.face(d.h));
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    surface.rebuild(mesh, normals, faces, options);
    changed.clear();
    report.invalid_patches_after = 0;
    for (const Face f : faces) {
      RepairReason why{};
      bool sampled = false;
      if (patch_is_valid(mesh, normals, surface, f, why, sampled)) continue;
      ++report.invalid_patches_after;
      if (round + 1 < kMaxRounds * 2) raise_for(f, why, round + 1 >= kMaxRounds);
    }
  }

  // What changed: vertices whose corner normals differ from their originals in any bit.
  std::vector<std::uint32_t> ids;
  for (const auto& [v, t] : touched) ids.push_back(v);
  std::sort(ids.begin(), ids.end());
  for (const std::uint32_t v : ids) {
    const Touched& t = touched.at(v);
    gather_fan(mesh, Vertex(v), fan);
    fan_normals(normals, fan, n);
    std::size_t corners = 0;
    for (std::size_t i = 0; i < n.size(); ++i) corners += !(n[i] == t.original[i]);
    if (corners == 0) continue;
    ++report.vertices;
    report.corners += corners;
    ++report.reasons[std::size_t(t.reason)];
    (t.level <= repair_blend_levels ? report.blended : report.split) += 1;
  }
  return surface;
}

}  // namespace geotrace
