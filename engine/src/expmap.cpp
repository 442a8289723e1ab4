#include "geotrace/engine/expmap.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <string>

#include "geotrace/accel/closest_point.h"
#include "geotrace/mesh/errors.h"

namespace geotrace {
namespace {

using Uv = std::array<double, 2>;

struct Sample {
  Vec3 flat;    // on M
  Vec3 lifted;  // the M-hat point at the same face coordinates
  Vec3 normal;  // unit M-hat normal there, oriented continuously along the ray from the seed's
  double rho = 0.0;
};

Sample lerp(const Sample& a, const Sample& b, double w) {
  return {a.flat + w * (b.flat - a.flat), a.lifted + w * (b.lifted - a.lifted),
          normalize(a.normal + w * (b.normal - a.normal)), a.rho + w * (b.rho - a.rho)};
}

// A step point of a ray: its sample, and the traced curve's point and unit tangent there.
struct StepPoint {
  Sample sample;
  Vec3 curve, tangent;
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
  const Vec3 curve = (2 * w3 - 3 * w2 + 1) * a.curve + (w3 - 2 * w2 + w) * arc * a.tangent + (-2 * w3 + 3 * w2) * b.curve +
                     (w3 - w2) * arc * b.tangent;
  const Vec3 along = a.curve + w * (b.curve - a.curve);  // where the linear interpolation put the curve
  s.flat = s.flat + (curve - along);
  s.lifted = s.lifted + (curve - along);
  return s;
}

// The ray's samples at arc lengths 0, delta, 2 delta, ... short of its end, and its end. The arc
// length of a step point is the sum of the chords between the traced curve's points before it
// (surface_xyz): i delta for a fixed png1 step, whose sectional step lands at chord distance delta.
// A ray traced with tangents (png1's automatic steps, about an edge long) measures each step's arc
// from its chord and end tangents instead, and interpolates between its step points along the
// Hermite cubic (between()).
std::vector<Sample> sample_ray(const Model& model, const GeodesicPath& ray, double delta, const Vec3& seed_normal) {
  const bool tangents = !ray.tangents.empty();
  std::vector<StepPoint> steps;
  for (std::size_t i = 0; i < ray.points.size(); ++i) {
    const PathPoint& p = ray.points[i];
    if (p.crossing) continue;
    const SurfaceSample lifted = model.surface().eval(p.point);
    StepPoint q{{p.xyz, lifted.position, lifted.normal, 0.0}, p.surface_xyz, tangents ? ray.tangents[i] : Vec3{}};
    if (dot(q.sample.normal, steps.empty() ? seed_normal : steps.back().sample.normal) < 0.0) q.sample.normal = -q.sample.normal;
    if (!steps.empty()) {
      const StepPoint& b = steps.back();
      const double chord = norm(q.curve - b.curve);
      q.sample.rho = b.sample.rho + (tangents ? arc_from_chord(chord, b.tangent, q.tangent) : chord);
    }
    steps.push_back(q);
  }
  std::vector<Sample> samples;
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
  return samples;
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
};

struct Sector {
  std::vector<Cell> cells;
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
};

Vec3 min(const Vec3& a, const Vec3& b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
Vec3 max(const Vec3& a, const Vec3& b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
}

// The cells between rays a and b (b at the larger angle): the samples of equal index on both,
// a triangle at the seed, then quads. `ua`, `ub` are the rays' unit directions in uv.
Sector make_sector(const std::vector<Sample>& a, const std::vector<Sample>& b, const Uv& ua, const Uv& ub) {
  Sector sector;
  bool folded = false;
  const std::size_t count = std::min(a.size(), b.size());
  for (std::size_t j = 0; j + 1 < count; ++j) {
    const std::array<const Sample*, 4> quad{&a[j], &a[j + 1], &b[j + 1], &b[j]};
    const std::size_t n = j == 0 ? 3 : 4;  // the first cell is a triangle
    Cell cell;
    Vec3 normal;
    double offset = 0.0, bend = 0.0, diameter = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      cell.corner[i] = quad[i]->flat;
      const Uv& direction = i < 2 ? ua : ub;
      cell.uv[i] = {quad[i]->rho * direction[0], quad[i]->rho * direction[1]};
      normal += quad[i]->normal;
      offset = std::max(offset, norm(quad[i]->flat - quad[i]->lifted));
      for (std::size_t k = 0; k < 4; ++k) {
        bend = std::max(bend, std::abs(dot(quad[k]->lifted - quad[i]->lifted, quad[i]->normal)));
        diameter = std::max(diameter, norm(quad[k]->flat - quad[i]->flat));
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = quad[(i + n - 1) % n]->flat;
      const Vec3& v = quad[i]->flat;
      const Vec3& q = quad[(i + 1) % n]->flat;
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
    sector.cells.push_back(cell);
  }
  return sector;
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
};

// Every cell within its tolerance of x (distance to the cell's two triangles); the nearest gives
// the uv when all of them agree to within `agree` (a box of that side in uv) and none is folded.
Location locate(const std::vector<Sector>& sectors, const Vec3& x, double agree) {
  Location out;
  double best = HUGE_VAL;
  Uv lo{HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL};
  for (const Sector& sector : sectors) {
    if (!in_box(x, sector.lo, sector.hi)) continue;
    for (const Cell& cell : sector.cells) {
      if (!in_box(x, cell.lo, cell.hi)) continue;
      const auto& c = cell.corner;
      const double distance2 = std::min(closest_point_on_triangle(x, c[0], c[1], c[2]).distance2,
                                        closest_point_on_triangle(x, c[0], c[2], c[3]).distance2);
      if (!(distance2 <= cell.tol * cell.tol)) continue;
      if (cell.folded) return {Located::ambiguous, {}};
      const std::optional<Uv> st = invert_bilinear(cell, x);
      // A vertex above the kink between two cells may project just outside both; allow 5% of
      // the cell (the gap is about the vertex's height times the kink angle), no more: beyond
      // the rim of the disc there is no extrapolation.
      constexpr double margin = 0.05;
      if (!st || std::min((*st)[0], (*st)[1]) < -margin || std::max((*st)[0], (*st)[1]) > 1.0 + margin) continue;
      const auto [s, t] = *st;
      const std::array<double, 4> w{(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t};
      Uv uv{};
      for (int i = 0; i < 4; ++i)
        for (int d = 0; d < 2; ++d) uv[d] += w[i] * cell.uv[i][d];
      for (int d = 0; d < 2; ++d) {
        lo[d] = std::min(lo[d], uv[d]);
        hi[d] = std::max(hi[d], uv[d]);
      }
      if (distance2 < best) {
        best = distance2;
        out = {Located::mapped, uv};
      }
    }
  }
  if (out.state == Located::mapped && (hi[0] - lo[0] > agree || hi[1] - lo[1] > agree)) return {Located::ambiguous, {}};
  return out;
}

}  // namespace

ExpMap compute_expmap(const Model& model, const SurfacePoint& seed, const ExpMapOptions& options) {
  if (!(options.radius > 0.0) || !std::isfinite(options.radius))
    throw InputError("expmap: radius must be a positive finite number, got " + std::to_string(options.radius));
  if (options.directions < 3)
    throw InputError("expmap: at least 3 directions are needed, got " + std::to_string(options.directions));
  const double delta = options.trace.step.length(model.mean_edge_length());
  if (!(delta > 0.0) || !std::isfinite(delta))
    throw InputError("expmap: step must be a positive finite number, got " + std::to_string(delta));
  if (!seed.face.valid() || seed.face.idx() >= model.mesh().face_count() ||
      !std::all_of(seed.bary.begin(), seed.bary.end(), [](double b) { return std::isfinite(b); }))
    throw InputError("expmap: the seed is not a point of the mesh");

  ExpMap map;
  map.seed = seed;
  map.radius = options.radius;
  const std::size_t n = std::size_t(options.directions);
  TraceOptions trace_options = options.trace;
  trace_options.length = options.radius;
  // Automatic steps are about an edge long: the samples between them follow the curve's tangents.
  trace_options.tangents = options.method == Method::png1 && options.trace.control == StepControl::automatic;
  const Vec3 seed_normal = model.surface().eval(seed).normal;
  map.rays.resize(n);
  std::vector<std::vector<Sample>> samples(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) {
    map.rays[k] = trace(model, options.method, seed, direction_at_angle(model, seed, 360.0 * double(k) / double(n)),
                        trace_options);
    samples[k] = sample_ray(model, map.rays[k], delta, seed_normal);
  });

  std::vector<Sector> sectors(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) {
    auto direction = [n](std::size_t i) {
      const double theta = 2.0 * std::numbers::pi * double(i) / double(n);
      return Uv{std::cos(theta), std::sin(theta)};
    };
    sectors[k] = make_sector(samples[k], samples[(k + 1) % n], direction(k), direction((k + 1) % n));
  });

  const HalfedgeMesh& mesh = model.mesh();
  std::vector<Location> located(mesh.vertex_count());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.vertex_count()), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Vertex vertex{std::uint32_t(v)};
      if (mesh.is_referenced(vertex)) located[v] = locate(sectors, mesh.position(vertex), delta);
    }
  });
  map.uv.resize(mesh.vertex_count());
  for (std::size_t v = 0; v < located.size(); ++v) {
    if (located[v].state == Located::mapped) {
      map.uv[v] = located[v].uv;
      ++map.inside;
    }
    map.ambiguous += located[v].state == Located::ambiguous;
  }
  return map;
}

}  // namespace geotrace
