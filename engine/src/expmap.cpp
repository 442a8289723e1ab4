#include "geotrace/engine/expmap.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <ostream>
#include <string>

#include "geotrace/accel/closest_point.h"
#include "geotrace/mesh/errors.h"
#include "arena.h"

namespace geotrace {
namespace {

using Uv = std::array<double, 2>;

struct Sample {
  Vec3 flat;    // on M
  Vec3 lifted;  // the M-hat point at the same face coordinates
  Vec3 normal;  // unit M-hat normal there, oriented continuously along the ray from the seed's
  Vec3 curve;   // the traced curve's point (on M-hat for png1)
  double rho = 0.0;
};

Sample lerp(const Sample& a, const Sample& b, double w) {
  return {a.flat + w * (b.flat - a.flat), a.lifted + w * (b.lifted - a.lifted),
          normalize(a.normal + w * (b.normal - a.normal)), a.curve + w * (b.curve - a.curve), a.rho + w * (b.rho - a.rho)};
}

// A step point of a ray: its sample, and the traced curve's point and unit tangent there.
struct StepPoint {
  Sample sample;
  Vec3 tangent;
};

// The arc length of a curve between two points a chord c apart whose unit tangents there make the
// angle theta: c (theta / 2) / sin(theta / 2), the arc of the circle with those end tangents,
// exact to O(c^3) of the curvature's change where the chord alone is short by k^2 c^3 / 24.
double arc_from_chord(double chord, const Vec3& ta, const Vec3& tb) {
  const double half = 0.5 * std::acos(std::clamp(dot(ta, tb), -1.0, 1.0));
  return half > 1e-8 ? chord * half / std::sin(half) : chord;
}

// The sample at fraction w of the way from step point a to step point b, an arc length `arc`
// apart. With tangents, the curve's point is their cubic Hermite interpolant in arc length
// (O(arc^4), where a straight line between step points an automatic step apart misses the curve
// by its sagitta k arc^2 / 8) and the flat and lifted points keep their offsets from it, linearly
// interpolated (they are offsets along the normal, which vary slowly); else all linear.
Sample between(const StepPoint& a, const StepPoint& b, double arc, double w, bool tangents) {
  Sample s = lerp(a.sample, b.sample, w);
  if (!tangents) return s;
  const double w2 = w * w, w3 = w2 * w;
  const Vec3 curve = (2 * w3 - 3 * w2 + 1) * a.sample.curve + (w3 - 2 * w2 + w) * arc * a.tangent +
                     (-2 * w3 + 3 * w2) * b.sample.curve + (w3 - w2) * arc * b.tangent;
  const Vec3 along = a.sample.curve + w * (b.sample.curve - a.sample.curve);  // where the linear interpolation put the curve
  s.flat = s.flat + (curve - along);
  s.lifted = s.lifted + (curve - along);
  s.curve = curve;
  return s;
}

// The ray's samples at arc lengths 0, delta, 2 delta, ... short of its end, and its end. The arc
// length of a step point is the sum of the chords between the traced curve's points before it
// (surface_xyz): i delta for a fixed png1 step, whose sectional step lands at chord distance delta.
// A ray traced with tangents (png1's automatic steps, about an edge long) measures each step's arc
// from its chord and end tangents instead, and interpolates between its step points along the
// Hermite cubic (between()).
void sample_ray(const Model& model, const GeodesicPath& ray, double delta, const Vec3& seed_normal,
                std::vector<Sample>& samples) {
  const bool tangents = !ray.tangents.empty();
  thread_local std::vector<StepPoint> steps;  // reused: no allocation per ray
  steps.clear();
  for (std::size_t i = 0; i < ray.points.size(); ++i) {
    const PathPoint& p = ray.points[i];
    if (p.crossing) continue;
    const SurfaceSample lifted = model.surface().eval(p.point);
    StepPoint q{{p.xyz, lifted.position, lifted.normal, p.surface_xyz, 0.0}, tangents ? ray.tangents[i] : Vec3{}};
    if (dot(q.sample.normal, steps.empty() ? seed_normal : steps.back().sample.normal) < 0.0) q.sample.normal = -q.sample.normal;
    if (!steps.empty()) {
      const StepPoint& b = steps.back();
      const double chord = norm(q.sample.curve - b.sample.curve);
      q.sample.rho = b.sample.rho + (tangents ? arc_from_chord(chord, b.tangent, q.tangent) : chord);
    }
    steps.push_back(q);
  }
  samples.clear();
  const double end = steps.back().sample.rho;
  std::size_t m = 0;
  for (std::size_t j = 0; double(j) * delta < end - 1e-9 * delta; ++j) {
    const double s = double(j) * delta;
    while (steps[m + 1].sample.rho <= s) ++m;  // stops before the last step point: its rho is end > s
    const double arc = steps[m + 1].sample.rho - steps[m].sample.rho;
    samples.push_back(between(steps[m], steps[m + 1], arc, (s - steps[m].sample.rho) / arc, tangents));
    samples.back().rho = s;
  }
  samples.push_back(steps.back().sample);
}

// A cell of a sector: corners a[j], a[j+1], b[j+1], b[j] on M, counter-clockwise about the
// normal (the seed twice in the first cell).
struct Cell {
  std::array<Vec3, 4> corner;
  std::array<Uv, 4> uv;
  Vec3 axis_u, axis_v;  // an orthonormal frame of the best-fit plane
  double tol = 0.0;     // a vertex at most this far from the cell is inside
  bool folded = false;  // the sector's rays have crossed here or before
  Vec3 lo, hi;          // bounding box grown by tol
  // The circles' bulge term at the cell's inner and outer ends (s = 0, 1): uv's w w' less the
  // surface's, w the chord between the rays at equal rho and w' its derivative in rho (bulge()).
  std::array<double, 2> bulge{};
  // The last cell of a sector that ends short of r (a boundary): how far beyond its outer edge,
  // in units of its radial length, a boundary vertex may lie and still be mapped (the cap between
  // the chord of the rays' ends and the boundary they met).
  double reach = 0.0;
  // The last triangle of a fan past a shorter ray's end (make_sector), when the longer ray ends at
  // a boundary too: its side t < 0 (-1) or t > 1 (+1) faces the boundary, and a boundary vertex may
  // lie up to a cell's width beyond it.
  int side = 0;
  // A triangle of that fan: it may reach across a hole the shorter ray met, so only the boundary's
  // own vertices are located in it, with the caps' checks.
  bool tail = false;
};

struct Sector {
  std::vector<Cell> cells;
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  // The neighbouring sector on ray a's (b's) side is empty: its other ray has no length (it left
  // the surface at once, from a seed on the boundary), so the wedge beside this sector up to the
  // boundary is covered by nothing else.
  bool open_a = false, open_b = false;
};

Vec3 min(const Vec3& a, const Vec3& b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
Vec3 max(const Vec3& a, const Vec3& b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
}

// The cells between rays a and b (b at the larger angle), into `sector`: the samples of equal
// index on both, a triangle at the seed, then quads. `ua`, `ub` are the rays' unit directions in
// uv.
void make_sector(const std::vector<Sample>& a, const std::vector<Sample>& b, const Uv& ua, const Uv& ub, double radius,
                 Sector& sector) {
  sector.cells.clear();
  sector.lo = Vec3{HUGE_VAL, HUGE_VAL, HUGE_VAL};
  sector.hi = Vec3{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  bool folded = false;
  // A cell of corners `quad` (counter-clockwise; n = 3 when corners 3 and 0 coincide), corner i
  // on the ray of direction dir[i].
  const auto add_cell = [&](const std::array<const Sample*, 4>& quad, const std::array<const Uv*, 4>& dir, std::size_t n) -> Cell& {
    Cell& cell = sector.cells.emplace_back();
    Vec3 normal;
    double offset = 0.0, bend = 0.0, diameter = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      cell.corner[i] = quad[i]->curve;
      cell.uv[i] = {quad[i]->rho * (*dir[i])[0], quad[i]->rho * (*dir[i])[1]};
      normal += quad[i]->normal;
      offset = std::max(offset, norm(quad[i]->flat - quad[i]->lifted));
      for (std::size_t k = i + 1; k < 4; ++k) {
        const Vec3 d = quad[k]->lifted - quad[i]->lifted;
        bend = std::max({bend, std::abs(dot(d, quad[i]->normal)), std::abs(dot(d, quad[k]->normal))});
        diameter = std::max(diameter, norm2(quad[k]->flat - quad[i]->flat));  // squared here
      }
    }
    diameter = std::sqrt(diameter);
    // Folded: the rays' curves (on M-hat, smooth; the corners' feet on M can shift sideways by
    // more than a thin cell's width at the mesh's kinks) no longer turn counter-clockwise.
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = quad[(i + n - 1) % n]->curve;
      const Vec3& v = quad[i]->curve;
      const Vec3& q = quad[(i + 1) % n]->curve;
      if (!(dot(cross(v - p, q - v), normal) > 0.0)) folded = true;
    }
    const auto& c = cell.corner;
    const Vec3 plane_normal = normalize(cross(c[2] - c[0], c[3] - c[1]));  // the diagonals' (Newell's) normal
    const Vec3 radial = c[1] - c[0] + c[2] - c[3];
    cell.axis_u = normalize(radial - dot(radial, plane_normal) * plane_normal);
    cell.axis_v = cross(plane_normal, cell.axis_u);
    cell.tol = bend + 2.0 * offset + 1e-3 * diameter;
    cell.folded = folded;
    const Vec3 grow{cell.tol, cell.tol, cell.tol};
    cell.lo = min(min(c[0], c[1]), min(c[2], c[3])) - grow;
    cell.hi = max(max(c[0], c[1]), max(c[2], c[3])) + grow;
    sector.lo = min(sector.lo, cell.lo);
    sector.hi = max(sector.hi, cell.hi);
    return cell;
  };
  const double uv_chord = std::hypot(ua[0] - ub[0], ua[1] - ub[1]);  // between the rays at rho = 1
  const std::size_t count = std::min(a.size(), b.size());
  const double spacing = count > 1 ? std::max(a[1].rho, b[1].rho) : 0.0;  // the samples' (or a ray's whole length)
  for (std::size_t j = 0; j + 1 < count; ++j) {
    Cell& cell = add_cell({&a[j], &a[j + 1], &b[j + 1], &b[j]}, {&ua, &ua, &ub, &ub}, j == 0 ? 3 : 4);  // a triangle at the seed
    // The bulge: chords w between the rays' curve points and their uv counterparts, at both ends.
    const double inner = 0.5 * (a[j].rho + b[j].rho), outer = 0.5 * (a[j + 1].rho + b[j + 1].rho);
    const double w0 = norm(a[j].curve - b[j].curve), w1 = norm(a[j + 1].curve - b[j + 1].curve);
    // Only where both rays have their samples at equal rho (up to 1e-3 of the sample spacing: the
    // rays' ends at r differ by the rounding of their arc lengths), not in a last cell where they
    // end apart, at a boundary.
    const double slack = 1e-3 * spacing;
    const bool level = std::abs(a[j].rho - b[j].rho) <= slack && std::abs(a[j + 1].rho - b[j + 1].rho) <= slack;
    if (level && outer - inner > 0.0) {
      const double dw = (w1 - w0) / (outer - inner);
      cell.bulge = {uv_chord * uv_chord * inner - w0 * dw, uv_chord * uv_chord * outer - w1 * dw};
    }
  }
  if (count < 2) return;
  // A sector that ends short of r ends at a boundary: its last cell reaches out to the boundary's
  // vertices beyond the chord of its rays' ends (at most that chord's length beyond it).
  if (std::min(a[count - 1].rho, b[count - 1].rho) < radius * (1.0 - 1e-6)) {
    Cell& last = sector.cells.back();
    const double length = 0.5 * (norm(last.corner[1] - last.corner[0]) + norm(last.corner[2] - last.corner[3]));
    const double chord = norm(last.corner[2] - last.corner[1]);
    if (length > 0.0) {
      last.reach = chord / length;
      const Vec3 grow{chord, chord, chord};
      last.lo = last.lo - grow;
      last.hi = last.hi + grow;
      sector.lo = min(sector.lo, last.lo);
      sector.hi = max(sector.hi, last.hi);
    }
  }
  // Where one ray ended at a boundary and the other goes on, a fan of triangles from the shorter
  // one's end to the longer one's further samples covers the sliver between them, each with the
  // seed triangle's layout (corners 3 and 0 the same point): for a shorter, (a_e, b_j+1, b_j);
  // for b shorter, (b_e, a_j, a_j+1). The last one, when the longer ray ends at a boundary too,
  // reaches out across the chord to its end for the boundary's vertices (side).
  const bool a_short = a.size() < b.size();
  const std::vector<Sample>& longer = a_short ? b : a;
  const Sample& end = a_short ? a.back() : b.back();
  const Uv& u_end = a_short ? ua : ub;
  const Uv& u_long = a_short ? ub : ua;
  for (std::size_t j = count - 1; j + 1 < longer.size(); ++j) {
    Cell& cell = a_short ? add_cell({&end, &longer[j + 1], &longer[j], &end}, {&u_end, &u_long, &u_long, &u_end}, 3)
                         : add_cell({&end, &longer[j], &longer[j + 1], &end}, {&u_end, &u_long, &u_long, &u_end}, 3);
    cell.tail = true;
    if (j + 2 == longer.size() && longer.back().rho < radius * (1.0 - 1e-6)) cell.side = a_short ? -1 : 1;
  }
}

double cross2(const Uv& a, const Uv& b) { return a[0] * b[1] - a[1] * b[0]; }

// Parameters (s, t) of x's projection onto the cell's plane under the bilinear map
// c0 + s (c1 - c0) + t (c3 - c0) + s t (c0 - c1 + c2 - c3): the root of the quadratic in t
// nearest to [0, 1], unclamped (a vertex slightly outside extrapolates). None when the
// projection lies where the map has no preimage.
std::optional<Uv> invert_bilinear(const Cell& cell, const Vec3& x) {
  const auto& c = cell.corner;
  auto flat = [&](const Vec3& d) { return Uv{dot(d, cell.axis_u), dot(d, cell.axis_v)}; };
  const Uv h = flat(x - c[0]), e = flat(c[1] - c[0]), f = flat(c[3] - c[0]), g = flat(c[0] - c[1] + c[2] - c[3]);
  const double k2 = cross2(g, f), k1 = cross2(e, f) + cross2(h, g), k0 = cross2(h, e);
  const double disc = k1 * k1 - 4.0 * k0 * k2;
  if (!(disc >= 0.0)) return std::nullopt;
  const double q = -0.5 * (k1 + std::copysign(std::sqrt(disc), k1));
  auto off = [](double t) { return std::max({0.0, -t, t - 1.0}); };
  double t = 0.5;  // x at the seed (h = 0 in the first cell): any t
  if (q != 0.0) t = k0 / q;
  if (k2 != 0.0 && (q == 0.0 || off(q / k2) < off(t))) t = q / k2;
  const Uv along{e[0] + t * g[0], e[1] + t * g[1]};
  const double length2 = along[0] * along[0] + along[1] * along[1];
  if (!(length2 > 0.0)) return std::nullopt;
  const double s = ((h[0] - t * f[0]) * along[0] + (h[1] - t * f[1]) * along[1]) / length2;
  return Uv{s, t};
}

enum class Located { outside, mapped, ambiguous };

struct Location {
  Located state = Located::outside;
  Uv uv{};
  bool cap = false;  // mapped in the cap beyond a cell that ends at the boundary
};

// Every cell within its tolerance of x (distance to the cell's two triangles); the nearest gives
// the uv when all of them agree to within `agree` (a box of that side in uv) and none is folded.
Location locate(const std::vector<Sector>& sectors, const Vec3& x, bool boundary, double agree) {
  // Hits inside cells, and hits beyond them in the caps and fans of the boundary: the latter count
  // only where the former found nothing, so an extrapolation never vetoes (or replaces) a hit.
  struct Hits {
    Location out;
    double best = HUGE_VAL;
    Uv lo{HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL};
  } inside, beyond;
  for (const Sector& sector : sectors) {
    if (!in_box(x, sector.lo, sector.hi)) continue;
    for (const Cell& cell : sector.cells) {
      if ((cell.tail && !boundary) || !in_box(x, cell.lo, cell.hi)) continue;
      const auto& c = cell.corner;
      double distance2 = std::min(closest_point_on_triangle(x, c[0], c[1], c[2]).distance2,
                                  closest_point_on_triangle(x, c[0], c[2], c[3]).distance2);
      // A boundary vertex may lie beyond the cell, up to the boundary: past a last cell that ends
      // at the boundary (reach), or beside a sector whose neighbour is empty (open sides).
      const bool open = sector.open_a || sector.open_b;
      const bool cap = boundary && (cell.reach > 0.0 || cell.side != 0 || cell.tail || open) && !cell.folded;
      if (cap && !(distance2 <= cell.tol * cell.tol)) {
        const Vec3 plane_normal = cross(cell.axis_u, cell.axis_v);
        const double height = dot(x - c[0], plane_normal);
        distance2 = height * height;
      }
      if (!(distance2 <= cell.tol * cell.tol)) continue;
      if (cell.folded) {
        if (cell.tail) continue;  // a fan's triangle turned over is no evidence of crossing rays
        return {Located::ambiguous, {}};
      }
      const std::optional<Uv> st = invert_bilinear(cell, x);
      // A vertex above the kink between two cells may project just outside both; allow 5% of
      // the cell (the gap is about the vertex's height times the kink angle), no more: beyond
      // the rim of the disc there is no extrapolation, but for the boundary's vertices in the
      // cap beyond a last cell that ends at the boundary.
      constexpr double margin = 0.05;
      const double outer = 1.0 + (cap ? std::max(cell.reach, margin) : margin);
      const double side_a = cap && (sector.open_a || cell.side < 0) ? -1.0 : -margin;
      const double side_b = cap && (sector.open_b || cell.side > 0) ? 2.0 : 1.0 + margin;
      if (!st || (*st)[0] < -margin || (*st)[0] > outer || (*st)[1] < side_a || (*st)[1] > side_b) continue;
      const auto [s, t] = *st;
      const std::array<double, 4> w{(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t};
      Uv uv{};
      for (int i = 0; i < 4; ++i)
        for (int d = 0; d < 2; ++d) uv[d] += w[i] * cell.uv[i][d];
      // The geodesic circle through a vertex bulges out of the chord between the rays by w^2 k / 8
      // mid-sector (k its geodesic curvature, w'/w), the uv circle by its own: the difference,
      // along the radius, takes the bilinear blend's O(dtheta^2) error out (§7).
      const double radius = std::sqrt(uv[0] * uv[0] + uv[1] * uv[1]);  // uv is bounded by r: no hypot needed
      if (radius > 0.0) {
        const double push = 0.5 * t * (1.0 - t) * ((1.0 - s) * cell.bulge[0] + s * cell.bulge[1]) / radius;
        uv = {uv[0] * (1.0 + push), uv[1] * (1.0 + push)};
      }
      const bool extrapolated =
          cell.tail || (cap && ((*st)[0] > 1.0 + margin || (*st)[1] < -margin || (*st)[1] > 1.0 + margin));
      Hits& hits = extrapolated ? beyond : inside;
      for (int d = 0; d < 2; ++d) {
        hits.lo[d] = std::min(hits.lo[d], uv[d]);
        hits.hi[d] = std::max(hits.hi[d], uv[d]);
      }
      if (distance2 < hits.best) {
        hits.best = distance2;
        hits.out = {Located::mapped, uv, extrapolated};
      }
    }
  }
  const Hits& hits = inside.out.state == Located::mapped ? inside : beyond;
  if (hits.out.state == Located::mapped && (hits.hi[0] - hits.lo[0] > agree || hits.hi[1] - hits.lo[1] > agree))
    return {Located::ambiguous, {}};
  return hits.out;
}

// What one thread reuses from seed to seed: marks of the vertices looked at (by epoch, so that
// nothing is cleared per seed), their distances along edges, and the search's heap.
struct Scratch {
  std::vector<std::uint32_t> seen;  // == epoch: looked at for the current seed
  std::vector<double> distance;     // along edges from the seed, for seen vertices
  std::uint32_t epoch = 0;
  std::vector<std::uint32_t> candidates;
  std::vector<std::pair<double, std::uint32_t>> heap;
  std::vector<std::vector<Sample>> samples;
  std::vector<double> angles;
  std::vector<std::uint32_t> order, merged;
  std::vector<Sector> sectors;
  std::vector<Location> located;

  explicit Scratch(std::size_t vertices) : seen(vertices, 0), distance(vertices, 0.0) {}
  void next_seed() {
    if (++epoch == 0) {  // wrapped after 2^32 seeds: forget every mark
      std::fill(seen.begin(), seen.end(), 0);
      epoch = 1;
    }
  }
};

// The longest edge at each vertex: how far beyond r a vertex of a face the disc reaches may lie.
std::vector<double> longest_edges(const HalfedgeMesh& mesh) {
  std::vector<double> reach(mesh.vertex_count(), 0.0);
  for (std::size_t e = 0; e < mesh.edge_count(); ++e) {
    const Halfedge h = HalfedgeMesh::halfedge(Edge{std::uint32_t(e)});
    const Vertex a = mesh.tail(h), b = mesh.tip(h);
    const double length = norm(mesh.position(a) - mesh.position(b));
    reach[a.idx()] = std::max(reach[a.idx()], length);
    reach[b.idx()] = std::max(reach[b.idx()], length);
  }
  return reach;
}

// Everything a batch checks and computes once.
struct Setup {
  double delta = 0.0;  // the sample spacing
  TraceOptions trace;
  std::vector<double> reach;  // longest_edges()
};

Setup set_up(const Model& model, const ExpMapOptions& options) {
  if (!(options.radius > 0.0) || !std::isfinite(options.radius))
    throw InputError("expmap: radius must be a positive finite number, got " + std::to_string(options.radius));
  if (options.directions != 0 && options.directions < 3)
    throw InputError("expmap: at least 3 directions are needed, got " + std::to_string(options.directions));
  Setup setup;
  const bool automatic = options.method == Method::png1 && options.trace.control == StepControl::automatic;
  setup.delta = (automatic ? options.samples : options.trace.step).length(model.mean_edge_length());
  if (!(setup.delta > 0.0) || !std::isfinite(setup.delta))
    throw InputError(std::string("expmap: ") + (automatic ? "sample spacing" : "step") +
                     " must be a positive finite number, got " + std::to_string(setup.delta));
  setup.trace = options.trace;
  setup.trace.length = options.radius;
  // Automatic steps are about an edge long: the samples between them follow the curve's tangents.
  setup.trace.tangents = automatic;
  check_trace_options(model, options.method, setup.trace);
  setup.reach = longest_edges(model.mesh());
  return setup;
}

void check_seed(const Model& model, const SurfacePoint& seed, const std::string& which) {
  if (!seed.face.valid() || seed.face.idx() >= model.mesh().face_count() ||
      !std::all_of(seed.bary.begin(), seed.bary.end(), [](double b) { return std::isfinite(b); }))
    throw InputError("expmap: " + which + " is not a point of the mesh");
}

ExpMapFrame frame_at(const Model& model, const SurfacePoint& seed) {
  ExpMapFrame frame;
  frame.normal = model.surface().eval(seed).normal;
  frame.u = direction_at_angle(model, seed, 0.0);
  frame.v = direction_at_angle(model, seed, 90.0);
  return frame;
}

// The vertices that may lie in the disc, into scratch.candidates (ascending), each with its
// distance from the seed along edges: a search out from the seed's face that goes on through a
// vertex u while |u - x0| <= extent + reach(u), extent being how far from the seed point x0 any
// cell reaches (its corners plus its tolerance). A vertex in a cell lies in a face the rays or
// the cells overlap, whose corners are within extent plus that face's longest edge of x0; faces
// overlapping the disc are edge-connected through such corners, so the search finds them all
// while it looks at no more than the disc and one ring of edges around it.
void find_candidates(const HalfedgeMesh& mesh, const Setup& setup, const SurfacePoint& seed, const Vec3& x0,
                     double extent, Scratch& scratch) {
  scratch.candidates.clear();
  scratch.heap.clear();
  auto& heap = scratch.heap;
  const auto later = [](const std::pair<double, std::uint32_t>& a, const std::pair<double, std::uint32_t>& b) {
    return a.first > b.first || (a.first == b.first && a.second > b.second);
  };
  // Dijkstra along edges from the seed point: the order is the distance's, so each vertex is
  // settled once and its distance is final when it is expanded.
  for (const Vertex c : mesh.corners(seed.face)) {
    heap.push_back({norm(mesh.position(c) - x0), c.idx()});
    std::push_heap(heap.begin(), heap.end(), later);
  }
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const auto [d, u] = heap.back();
    heap.pop_back();
    if (scratch.seen[u] == scratch.epoch) continue;
    scratch.seen[u] = scratch.epoch;
    scratch.distance[u] = d;
    scratch.candidates.push_back(u);
    const Vec3& p = mesh.position(Vertex{u});
    if (!(norm(p - x0) <= extent + setup.reach[u])) continue;
    for (const Dart dart : mesh.outgoing(Vertex{u})) {
      const Vertex w = mesh.tip(dart.h);
      if (scratch.seen[w.idx()] == scratch.epoch) continue;
      heap.push_back({d + norm(mesh.position(w) - p), w.idx()});
      std::push_heap(heap.begin(), heap.end(), later);
    }
  }
  std::sort(scratch.candidates.begin(), scratch.candidates.end());
}

// The automatic count's refinement: at most this many rounds of bisection, and this many rays.
constexpr int kRefineRounds = 6;
constexpr std::size_t kMaxRays = 1000000;

// A ray tracer per thread, made on first use (PathTracer reuses its buffers from ray to ray).
class RayTracers {
 public:
  RayTracers(const Model& model, Method method, const TraceOptions& options)
      : model_(model), method_(method), options_(options) {}
  PathTracer& local() {
    std::unique_ptr<PathTracer>& t = tracers_.local();
    if (!t) t = std::make_unique<PathTracer>(model_, method_, options_);
    return *t;
  }

 private:
  const Model& model_;
  Method method_;
  const TraceOptions& options_;
  tbb::enumerable_thread_specific<std::unique_ptr<PathTracer>> tracers_;
};

// One seed's map: its rays, sectors and the located candidates, into `out` (and its rays into
// `rays` when given). `parallel`: the seed's rays and vertices on every thread (few seeds); else
// all on this one (a batch keeps every thread busy with seeds).
void map_seed(const Model& model, const Setup& setup, RayTracers& tracers, int n_rays, bool refine,
              const SurfacePoint& seed, bool parallel, Scratch& scratch, SeedExpMap& out, std::vector<GeodesicPath>* rays) {
  const auto for_each = [parallel](std::size_t count, const auto& body) {
    if (parallel)
      tbb::parallel_for(std::size_t(0), count, body);
    else
      for (std::size_t k = 0; k < count; ++k) body(k);
  };
  out.seed = seed;
  out.frame = frame_at(model, seed);
  out.vertex.clear();
  out.uv.clear();
  out.ambiguous = out.unmapped = 0;
  // The rays, in the order traced (samples[i], angles[i] in degrees), and `order`, their indices
  // by angle. The automatic count then bisects every gap where neighbouring rays drift apart by
  // more than the spacing (rays spreading faster than in the plane: negative curvature, ridges),
  // round after round.
  auto& samples = scratch.samples;
  auto& angles = scratch.angles;
  auto& order = scratch.order;
  std::vector<GeodesicPath> traced;  // with `rays` only
  const auto trace_rays = [&](std::size_t first) {
    const std::size_t count = angles.size();
    samples.resize(count);
    if (rays) traced.resize(count);
    for_each(count - first, [&](std::size_t i) {
      const std::size_t k = first + i;
      // direction_at_angle(seed, angles[k]), from the frame computed once per seed.
      const double theta = angles[k] * std::numbers::pi / 180.0;
      GeodesicPath ray = tracers.local().trace(seed, std::cos(theta) * out.frame.u + std::sin(theta) * out.frame.v);
      sample_ray(model, ray, setup.delta, out.frame.normal, samples[k]);
      if (rays) traced[k] = std::move(ray);
    });
  };
  angles.clear();
  order.clear();
  for (int k = 0; k < n_rays; ++k) {
    angles.push_back(360.0 * double(k) / double(n_rays));
    order.push_back(std::uint32_t(k));
  }
  trace_rays(0);
  if (refine) {
    const double limit = kExpMapRaySpacing * model.mean_edge_length();
    for (int round = 0; round < kRefineRounds && angles.size() < kMaxRays; ++round) {
      const std::size_t first = angles.size();
      auto& merged = scratch.merged;
      merged.clear();
      for (std::size_t i = 0; i < order.size(); ++i) {
        const std::uint32_t a = order[i], b = order[(i + 1) % order.size()];
        merged.push_back(a);
        const std::vector<Sample>& sa = samples[a];
        const std::vector<Sample>& sb = samples[b];
        // The largest distance between the rays' samples at equal rho; beyond the shorter's end
        // (a boundary), from its last sample: a ray that goes on past a boundary its neighbour
        // met gets a ray between them, and the boundary is followed to within the spacing.
        double gap = 0.0;
        for (std::size_t j = 0; j < std::max(sa.size(), sb.size()); ++j)
          gap = std::max(gap, norm(sa[std::min(j, sa.size() - 1)].curve - sb[std::min(j, sb.size() - 1)].curve));
        if (!(gap > limit) || angles.size() >= kMaxRays) continue;
        const double end = i + 1 < order.size() ? angles[b] : angles[b] + 360.0;
        merged.push_back(std::uint32_t(angles.size()));
        angles.push_back(0.5 * (angles[a] + end));
      }
      if (angles.size() == first) break;
      std::swap(order, merged);
      trace_rays(first);
    }
  }
  const std::size_t n = order.size();
  out.directions = int(n);
  if (rays) {
    rays->clear();
    for (const std::uint32_t k : order) rays->push_back(std::move(traced[k]));
  }
  auto& sectors = scratch.sectors;
  sectors.resize(n);
  for_each(n, [&](std::size_t k) {
    auto direction = [&](std::size_t i) {
      const double theta = angles[order[i]] * std::numbers::pi / 180.0;
      return Uv{std::cos(theta), std::sin(theta)};
    };
    make_sector(samples[order[k]], samples[order[(k + 1) % n]], direction(k), direction((k + 1) % n), setup.trace.length,
                sectors[k]);
  });

  // Open sides: a sector beside an empty one reaches out by its own width on that side.
  for (std::size_t k = 0; k < n; ++k) {
    Sector& sector = sectors[k];
    if (sector.cells.empty()) continue;
    sector.open_a = sectors[(k + n - 1) % n].cells.empty();
    sector.open_b = sectors[(k + 1) % n].cells.empty();
    if (!sector.open_a && !sector.open_b) continue;
    for (Cell& cell : sector.cells) {
      const double width = std::max(norm(cell.corner[1] - cell.corner[2]), norm(cell.corner[0] - cell.corner[3]));
      const Vec3 grow{width, width, width};
      cell.lo = cell.lo - grow;
      cell.hi = cell.hi + grow;
      sector.lo = min(sector.lo, cell.lo);
      sector.hi = max(sector.hi, cell.hi);
    }
  }

  const HalfedgeMesh& mesh = model.mesh();
  const Vec3 x0 = mesh.position(seed);
  double extent = 0.0;
  for (const Sector& sector : sectors)
    for (const Cell& cell : sector.cells)
      for (const Vec3& c : cell.corner) extent = std::max(extent, norm(c - x0) + cell.tol);
  scratch.next_seed();
  find_candidates(mesh, setup, seed, x0, extent, scratch);
  const std::size_t m = scratch.candidates.size();
  scratch.located.resize(m);
  for_each(m, [&](std::size_t i) {
    const Vertex v{scratch.candidates[i]};
    scratch.located[i] = locate(sectors, mesh.position(v), mesh.is_boundary(v), setup.delta);
  });
  const double certain = 0.9 * setup.trace.length;
  for (std::size_t i = 0; i < m; ++i) {
    const std::uint32_t v = scratch.candidates[i];
    const Location& at = scratch.located[i];
    // A boundary vertex mapped in a cap must be inside the disc and no closer in uv than in space
    // (the geodesic is never shorter than the straight line): otherwise the extrapolation is not
    // to be trusted and the vertex is left out.
    const double rho = std::sqrt(at.uv[0] * at.uv[0] + at.uv[1] * at.uv[1]);
    const bool trusted = !at.cap || (rho <= setup.trace.length &&
                                     norm(mesh.position(Vertex{v}) - x0) <= rho + 0.01 * model.mean_edge_length());
    if (at.state == Located::mapped && trusted) {
      out.vertex.push_back(v);
      out.uv.push_back(at.uv);
      continue;
    }
    out.ambiguous += at.state == Located::ambiguous;
    out.unmapped += at.state == Located::ambiguous || scratch.distance[v] <= certain;
  }
}

int ray_count(const Model& model, const ExpMapOptions& options) {
  return options.directions != 0 ? options.directions : auto_directions(model, options.radius);
}

}  // namespace

int auto_directions(const Model& model, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InputError("expmap: radius must be a positive finite number, got " + std::to_string(radius));
  const double rays = std::ceil(2.0 * std::numbers::pi * radius / (kExpMapRaySpacing * model.mean_edge_length()));
  if (!(rays <= 1e6))
    throw InputError("expmap: radius " + std::to_string(radius) + " needs more than 1e6 rays (" +
                     std::to_string(kExpMapRaySpacing) + " h apart); give --directions");
  return std::max(8, int(rays));
}

ExpMap compute_expmap(const Model& model, const SurfacePoint& seed, const ExpMapOptions& options) {
  const Setup setup = set_up(model, options);
  check_seed(model, seed, "the seed");
  const int n = ray_count(model, options);
  ExpMap map;
  map.seed = seed;
  map.radius = options.radius;
  Scratch scratch(model.mesh().vertex_count());
  SeedExpMap sparse;
  RayTracers tracers(model, options.method, setup.trace);
  run_on_threads(thread_count(options.threads),
                 [&] { map_seed(model, setup, tracers, n, options.directions == 0, seed, true, scratch, sparse, &map.rays); });
  map.frame = sparse.frame;
  map.uv.resize(model.mesh().vertex_count());
  for (std::size_t i = 0; i < sparse.vertex.size(); ++i) map.uv[sparse.vertex[i]] = sparse.uv[i];
  map.inside = sparse.vertex.size();
  map.ambiguous = sparse.ambiguous;
  map.unmapped = sparse.unmapped;
  return map;
}

void compute_expmaps(const Model& model, std::span<const SurfacePoint> seeds, const ExpMapOptions& options,
                     const std::function<void(SeedExpMap&)>& sink) {
  const Setup setup = set_up(model, options);
  for (std::size_t i = 0; i < seeds.size(); ++i) check_seed(model, seeds[i], "seed " + std::to_string(i));
  const int n = ray_count(model, options);
  const int threads = thread_count(options.threads);
  const std::size_t vertices = model.mesh().vertex_count();
  tbb::enumerable_thread_specific<Scratch> scratch([vertices] { return Scratch(vertices); });
  RayTracers tracers(model, options.method, setup.trace);
  // Fewer seeds than threads: each seed's rays shared among the threads instead.
  const bool parallel = seeds.size() < std::size_t(threads);
  // The maps in flight, reused: the first stage takes one, the last gives it back.
  std::mutex lock;
  std::vector<std::unique_ptr<SeedExpMap>> all;
  std::vector<SeedExpMap*> free;
  std::size_t next = 0;
  const auto hand_out = [&](tbb::flow_control& control) -> SeedExpMap* {
    if (next == seeds.size()) {
      control.stop();
      return nullptr;
    }
    std::lock_guard guard(lock);
    if (free.empty()) {
      all.push_back(std::make_unique<SeedExpMap>());
      free.push_back(all.back().get());
    }
    SeedExpMap* map = free.back();
    free.pop_back();
    map->index = next++;
    return map;
  };
  const auto map_one = [&](SeedExpMap* map) {
    if (parallel) {  // a thread waiting in the seed's parallel loops may start another seed: no thread-local scratch
      Scratch own(vertices);
      map_seed(model, setup, tracers, n, options.directions == 0, seeds[map->index], true, own, *map, nullptr);
    } else {
      map_seed(model, setup, tracers, n, options.directions == 0, seeds[map->index], false, scratch.local(), *map, nullptr);
    }
    return map;
  };
  const auto deliver = [&](SeedExpMap* map) {
    sink(*map);
    std::lock_guard guard(lock);
    free.push_back(map);
  };
  using tbb::filter_mode, tbb::make_filter;
  run_on_threads(threads, [&] {
    tbb::parallel_pipeline(std::size_t(threads) * 4,
                           make_filter<void, SeedExpMap*>(filter_mode::serial_in_order, hand_out) &
                               make_filter<SeedExpMap*, SeedExpMap*>(filter_mode::parallel, map_one) &
                               make_filter<SeedExpMap*, void>(filter_mode::serial_in_order, deliver));
  });
}

}  // namespace geotrace
