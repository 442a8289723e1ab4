#include "geotrace/mesh/normal_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace geotrace {

namespace {

constexpr double degrees = std::numbers::pi / 180.0;
// Unknowns of the height function z = sum a_k m_k(x, y) without the constant (the vertex lies on
// the surface): x, y, x^2, xy, y^2 (degree 2), and x^3, x^2 y, x y^2, y^3 (degree 3).
constexpr int quadratic_terms = 5, cubic_terms = 9;
// Points each fit needs: its unknowns and a margin, so that one stray point cannot steer it.
constexpr std::size_t quadratic_points = 7, cubic_points = 12;
// A Cholesky pivot below this fraction of the largest diagonal entry: the neighbours do not
// determine the polynomial (collinear rings, coincident vertices).
constexpr double singular_pivot = 1e-10;
// A neighbour higher above the tangent plane than it is far along it (a slope beyond 45 degrees):
// the ring folds or turns too fast to be a height function over that plane. On sampled smooth
// surfaces the two-ring's slopes stay far lower (the 642-vertex icosphere: 0.15).
constexpr double fold_slope = 1.0;

using Matrix = std::array<std::array<double, cubic_terms>, cubic_terms>;
using Vector = std::array<double, cubic_terms>;

// Solves m a = b for the leading n x n block by Cholesky, in place; false if m is not positive
// definite within singular_pivot.
bool cholesky_solve(Matrix& m, Vector& b, int n) {
  double largest = 0.0;
  for (int i = 0; i < n; ++i) largest = std::max(largest, m[i][i]);
  for (int j = 0; j < n; ++j) {
    double d = m[j][j];
    for (int k = 0; k < j; ++k) d -= m[j][k] * m[j][k];
    if (!(d > singular_pivot * largest)) return false;
    m[j][j] = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double s = m[i][j];
      for (int k = 0; k < j; ++k) s -= m[i][k] * m[j][k];
      m[i][j] = s / m[j][j];
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    for (int k = 0; k < i; ++k) b[i] -= m[i][k] * b[k];
    b[i] /= m[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T a = y
    for (int k = i + 1; k < n; ++k) b[i] -= m[k][i] * b[k];
    b[i] /= m[i][i];
  }
  return true;
}

// Some unit vector perpendicular to unit n.
Vec3 perpendicular(const Vec3& n) {
  const Vec3 a = std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalize(a - dot(a, n) * n);
}

}  // namespace

const char* to_string(FitFallback why) noexcept {
  constexpr const char* names[fit_fallback_reasons] = {"none", "crease", "folded", "too_few", "degenerate", "deviates"};
  return std::size_t(why) < fit_fallback_reasons ? names[std::size_t(why)] : "unknown";
}

namespace {

// The neighbours of v (each once, in fan order) into `out`, which is cleared first.
void ring_of(const HalfedgeMesh& mesh, Vertex v, std::vector<std::uint32_t>& out) {
  out.clear();
  for (const Dart d : mesh.faces_around(v))
    for (const Vertex u : mesh.corners(mesh.face(d.h)))
      if (u != v && std::find(out.begin(), out.end(), u.idx()) == out.end()) out.push_back(u.idx());
}

}  // namespace

VertexRings::VertexRings(const HalfedgeMesh& mesh) : offsets_(mesh.vertex_count() + 1, 0) {
  // One walk per vertex: each block of vertices gathers its rings into a part of its own, then
  // the parts are copied into place (the same layout for any thread count).
  constexpr std::size_t block = 4096;
  const std::size_t nv = mesh.vertex_count(), blocks = (nv + block - 1) / block;
  std::vector<std::vector<std::uint32_t>> parts(blocks);
  tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
    std::vector<std::uint32_t> ring;
    std::vector<std::uint32_t>& part = parts[b];
    part.reserve(7 * block);
    for (std::size_t v = b * block; v < std::min(nv, (b + 1) * block); ++v) {
      ring_of(mesh, Vertex{std::uint32_t(v)}, ring);
      offsets_[v + 1] = std::uint32_t(ring.size());
      part.insert(part.end(), ring.begin(), ring.end());
    }
  });
  for (std::size_t v = 0; v < nv; ++v) offsets_[v + 1] += offsets_[v];
  neighbours_.resize(offsets_[nv]);
  tbb::parallel_for(std::size_t(0), blocks,
                    [&](std::size_t b) { std::copy(parts[b].begin(), parts[b].end(), neighbours_.begin() + offsets_[b * block]); });
}

NormalFitter::NormalFitter(const HalfedgeMesh& mesh, const VertexRings& rings)
    : mesh_(mesh), rings_(rings), stamp_(mesh.vertex_count(), 0) {
  ring_.reserve(64);
  points_.reserve(64);
}

bool NormalFitter::gather(Vertex v, FitFallback& why) {
  if (++tick_ == 0) {  // wrapped: forget every stamp
    std::fill(stamp_.begin(), stamp_.end(), 0);
    tick_ = 1;
  }
  ring_.clear();
  stamp_[v.idx()] = tick_;
  const auto collect = [&](Vertex u) {
    for (const std::uint32_t w : rings_.of(u))
      if (stamp_[w] != tick_) {
        stamp_[w] = tick_;
        ring_.push_back(Vertex{w});
      }
  };
  // The fan's faces oriented alike (a vertex's disc is orientable): a crease shows as two
  // consecutive faces whose normals turn by more than the crease angle.
  const double crease = std::cos(normal_fit_crease_degrees * degrees);
  Vec3 previous;
  bool first = true;
  for (const Dart d : mesh_.faces_around(v)) {
    const Vec3 n = (d.flipped ? -1.0 : 1.0) * mesh_.face_normal(mesh_.face(d.h));
    if (!first && dot(previous, n) < crease) return (why = FitFallback::crease), false;
    previous = n;
    first = false;
  }
  // The one-ring, then the two-ring: the one-ring's neighbours.
  collect(v);
  const std::size_t ring1 = ring_.size();
  for (std::size_t i = 0; i < ring1; ++i) collect(ring_[i]);
  if (ring_.size() < quadratic_points) return (why = FitFallback::too_few), false;
  points_.resize(ring_.size());
  for (std::size_t i = 0; i < ring_.size(); ++i) points_[i] = mesh_.position(ring_[i]);
  return true;
}

std::optional<Vec3> NormalFitter::solve(const Vec3& origin, const Vec3& normal, FitFallback& why) const {
  return points_.size() >= cubic_points ? solve_with<cubic_terms>(origin, normal, why)
                                        : solve_with<quadratic_terms>(origin, normal, why);
}

template <int Terms>
std::optional<Vec3> NormalFitter::solve_with(const Vec3& origin, const Vec3& normal, FitFallback& why) const {
  const Vec3 e1 = perpendicular(normal), e2 = cross(normal, e1);
  double radius2 = 0.0;
  for (const Vec3& q : points_) radius2 = std::max(radius2, norm2(q - origin));
  if (!(radius2 > 0.0)) return (why = FitFallback::degenerate), std::nullopt;
  const double scale = 1.0 / std::sqrt(radius2);  // coordinates within [-1, 1]: a well-scaled system
  // The normal equations' entries are moments: sum x^(a + c) y^(b + d) for the monomials x^a y^b
  // and x^c y^d, so the points are summed into the moments x^i y^j (2 <= i + j <= 2 * degree)
  // and z x^a y^b, not into the 45 products of the monomials.
  constexpr int degree = Terms == cubic_terms ? 3 : 2, top = 2 * degree;
  double moment[top + 1][top + 1] = {}, rhs[degree + 1][degree + 1] = {};
  for (const Vec3& q : points_) {
    const Vec3 d = (q - origin) * scale;
    const double x = dot(d, e1), y = dot(d, e2), z = dot(d, normal);
    if (z * z > fold_slope * fold_slope * (x * x + y * y)) return (why = FitFallback::folded), std::nullopt;
    double xp[top + 1], yp[top + 1];
    xp[0] = yp[0] = 1.0;
    for (int k = 1; k <= top; ++k) xp[k] = xp[k - 1] * x, yp[k] = yp[k - 1] * y;
    for (int i = 0; i <= top; ++i)
      for (int j = 0; i + j <= top; ++j) moment[i][j] += xp[i] * yp[j];
    for (int i = 0; i <= degree; ++i)
      for (int j = 0; i + j <= degree; ++j) rhs[i][j] += z * xp[i] * yp[j];
  }
  // The monomials in the order x, y, x^2, xy, y^2, x^3, x^2 y, x y^2, y^3: exponents of x and y.
  constexpr int ex[cubic_terms] = {1, 0, 2, 1, 0, 3, 2, 1, 0}, ey[cubic_terms] = {0, 1, 0, 1, 2, 0, 1, 2, 3};
  Matrix m{};
  Vector b{};
  for (int i = 0; i < Terms; ++i) {
    b[i] = rhs[ex[i]][ey[i]];
    for (int j = 0; j < Terms; ++j) m[i][j] = moment[ex[i] + ex[j]][ey[i] + ey[j]];
  }
  if (!cholesky_solve(m, b, Terms)) return (why = FitFallback::degenerate), std::nullopt;
  // z = b0 x + b1 y + ...: the gradient at the vertex is (b0, b1) in the (e1, e2) frame.
  return normalize(normal - b[0] * e1 - b[1] * e2);
}

std::optional<Vec3> NormalFitter::fit(Vertex v, const Vec3& reference, FitFallback& why) {
  why = FitFallback::none;
  if (!gather(v, why)) return std::nullopt;
  const Vec3 p = mesh_.position(v);
  // One fit over the reference plane: fitting again over the fitted tangent plane changed M-hat's
  // distance from the surface by under 1% on the test surfaces (the jittered icosphere: 1.617e-5
  // against 1.609e-5), at twice the cost.
  const std::optional<Vec3> n = solve(p, reference, why);
  if (!n) return std::nullopt;
  if (dot(*n, reference) < std::cos(normal_fit_max_turn_degrees * degrees))
    return (why = FitFallback::deviates), std::nullopt;
  return n;
}

}  // namespace geotrace
