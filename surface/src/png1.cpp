#include "geotrace/surface/png1.h"

#include <sys/mman.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <new>
#include <vector>

#include "geotrace/mesh/gram.h"

namespace geotrace {

namespace {

// PN tangent point: P_a plus a third of the edge projected into the tangent plane of N_a.
Vec3 pn_tangent(const Vec3& pa, const Vec3& pb, const Vec3& na) { return (2.0 * pa + pb - dot(pb - pa, na) * na) / 3.0; }

// The shared boundary point t_ab of edge (a, b). At a crease end (the neighbour's normal at a
// differs from ours) it follows the crease line cross(n_a, n_a'), which both faces compute
// identically up to sign, so the boundary curve stays shared.
Vec3 boundary_tangent(const Vec3& pa, const Vec3& pb, const Vec3& na, const Vec3* na_other) {
  if (na_other) {
    Vec3 d = cross(na, *na_other);
    const double len = norm(d);
    if (len > 1e-12) {
      d = d / len;
      if (dot(d, pb - pa) < 0.0) d = -d;
      return pa + (norm(pb - pa) / 3.0) * d;
    }
  }
  return pn_tangent(pa, pb, na);
}

bool parallel(const Vec3& a, const Vec3& b) { return norm(cross(a, b)) <= 1e-12; }

// Pass 1 of the build: per corner (3 f + i), whether its PN panel folds (its two tangent points
// leave the corner on the wrong side of the normal). Such a corner takes its face's flat normal,
// in that face only; the neighbours see it (patch_normal) and treat the shared edge as a crease,
// so the boundary curve stays shared.
std::vector<std::uint8_t> folded_panels(const HalfedgeMesh& mesh, const CornerNormals& normals, std::size_t& count) {
  const std::size_t nf = mesh.face_count();
  std::vector<std::uint8_t> fold(3 * nf);
  tbb::combinable<std::size_t> folded;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t fi = range.begin(); fi != range.end(); ++fi) {
      const Face f{std::uint32_t(fi)};
      const auto& cv = mesh.corners(f);
      const double orientation = mesh.flipped(f) ? -1.0 : 1.0;
      const Vec3 P[3] = {mesh.position(cv[0]), mesh.position(cv[1]), mesh.position(cv[2])};
      for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const Vec3& n = normals.at(f, a);
        const double turn = orientation * dot(cross(pn_tangent(P[a], P[b], n) - P[a], pn_tangent(P[a], P[c], n) - P[a]), n);
        fold[3 * fi + a] = !(turn > 0.0);
        folded.local() += fold[3 * fi + a];
      }
    }
  });
  count = folded.combine([](std::size_t x, std::size_t y) { return x + y; });
  return fold;
}

// The normal a corner's patch uses: its face's own normal where the corner folds.
Vec3 patch_normal(const HalfedgeMesh& mesh, const CornerNormals& normals, const std::vector<std::uint8_t>& fold, Face f,
                  int i) {
  return fold[3 * f.idx() + i] ? mesh.face_normal(f) : normals.at(f, i);
}

// Per edge k = (a, b) = (k, k + 1) of a face: the neighbour's normals at a and b where they
// differ from ours (a crease), and the edge-plane normal m_e.
struct EdgeData {
  Vec3 other[3][2];
  bool differs[3][2] = {};
  Vec3 normal[3];
  std::uint8_t creases = 0;  // bit k: edge k is a crease edge
  const Vec3* other_at(int k, int e) const { return differs[k][e] ? &other[k][e] : nullptr; }
};

EdgeData edge_data(const HalfedgeMesh& mesh, const CornerNormals& normals, const std::vector<std::uint8_t>& fold, Face f,
                   const Vec3 N[3], const Vec3& flat, const SurfaceOptions& options) {
  EdgeData out;
  const auto& cv = mesh.corners(f);
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3;
    const Halfedge h = mesh.corner_halfedge(f, mesh.flipped(f) ? b : a);  // runs between a and b
    const Halfedge t = HalfedgeMesh::twin(h);
    Vec3 m = normalize(N[a] + N[b]);
    bool crease = false;
    if (!mesh.is_exterior(t)) {
      const Face g = mesh.face(t);
      const Vec3 ng[2] = {patch_normal(mesh, normals, fold, g, mesh.corner(g, cv[a])),
                          patch_normal(mesh, normals, fold, g, mesh.corner(g, cv[b]))};
      for (int e = 0; e < 2; ++e) {
        if (!parallel(ng[e], N[e == 0 ? a : b])) {
          out.other[k][e] = ng[e];
          out.differs[k][e] = true;
          crease = true;
        }
      }
      if (options.edge_normal == EdgeNormal::faces && !crease) {
        const double s = mesh.twisted(HalfedgeMesh::edge(h)) ? -1.0 : 1.0;
        const Vec3 mf = normalize(mesh.face_normal(f) + s * mesh.face_normal(g));
        if (norm2(mf) > 0.0) m = mf;
      }
    }
    if (crease) out.creases |= std::uint8_t(1u << k);
    if (!(norm2(m) > 0.0)) m = flat;
    out.normal[k] = m;
  }
  return out;
}

using Rows = std::array<std::array<Vec3, 3>, 3>;

// The first rows of the per-edge sub-patches (A shaped like corner a, B like corner b; see
// Png1Surface::Patch) from the corners P, normals N, boundary tangent points T and edge-plane
// normals; plain PN (or an edge along a corner normal, with no panel to copy) gets PN's b111.
void sub_patch_rows(SurfaceKind kind, const Vec3 P[3], const Vec3 N[3], const Vec3 T[3][3], const Vec3 edge_normal[3],
                    const Vec3& flat, Rows& rows_a, Rows& rows_b) {
  const Vec3 E = (T[0][1] + T[1][0] + T[1][2] + T[2][1] + T[2][0] + T[0][2]) / 6.0;
  const Vec3 b111_pn = E + (E - (P[0] + P[1] + P[2]) / 3.0) / 2.0;
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3, c = (k + 2) % 3;
    auto& A = rows_a[k];
    auto& B = rows_b[k];
    if (kind == SurfaceKind::pn) {
      A = B = {T[a][c], b111_pn, T[b][c]};
      continue;
    }
    const Vec3 Q[4] = {P[a], T[a][b], T[b][a], P[b]};
    const Vec3 mu[3] = {N[a], edge_normal[k], N[b]};
    double L[3];
    Vec3 x[3], y[3];
    for (int i = 0; i < 3; ++i) {
      const Vec3 d = Q[i + 1] - Q[i];
      L[i] = norm(d);
      x[i] = L[i] > 0.0 ? d / L[i] : Vec3{};
      Vec3 yi = cross(mu[i], x[i]);
      if (i == 1 && !(norm(yi) > 1e-12)) yi = cross(normalize(N[a] + N[b]), x[i]);  // m_e along the edge
      if (i == 1 && !(norm(yi) > 1e-12)) yi = cross(flat, x[i]);
      y[i] = normalize(yi);
    }
    const Vec3 r = T[a][c] - P[a], rho = T[b][c] - T[b][a];
    const double xa = dot(r, x[0]), ya = dot(r, y[0]), xb = dot(rho, x[2]), yb = dot(rho, y[2]);
    if (L[0] > 0.0 && L[2] > 0.0) {
      A = {T[a][c], Q[1] + (L[1] / L[0]) * (xa * x[1] + ya * y[1]), Q[2] + (L[2] / L[0]) * (xa * x[2] + ya * y[2])};
      B = {P[a] + (L[0] / L[2]) * (xb * x[0] + yb * y[0]), Q[1] + (L[1] / L[2]) * (xb * x[1] + yb * y[1]), T[b][c]};
    } else {  // an edge along a corner normal: no panel to copy; fall back to PN
      A = B = {T[a][c], b111_pn, T[b][c]};
    }
  }
}

}  // namespace

Png1Surface::Patch* Png1Surface::allocate_patches(std::size_t n) {
  const std::size_t bytes = std::max<std::size_t>(n, 1) * sizeof(Patch);
  void* p = ::operator new[](bytes, std::align_val_t(alignof(Patch)));
  // Fault the pages in with one call (Linux 5.14 and later; elsewhere the faults come one page at
  // a time, as before): for `geotrace info` on a million faces, 1.7-2.0 -> 0.9-1.2 s of system
  // time on a KVM guest, where each page fault is a trap. (Transparent huge pages, asked for with
  // MADV_HUGEPAGE, made a million-face build 3x slower in one run here: the kernel compacts
  // memory on the faults.)
#ifdef MADV_POPULATE_WRITE
  constexpr std::uintptr_t page = 4096;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);  // a hint: failure is harmless
#endif
  return static_cast<Patch*>(p);
}

void Png1Surface::FreePatches::operator()(Patch* p) const noexcept {
  ::operator delete[](p, std::align_val_t(alignof(Patch)));
}

Png1Surface::Png1Surface(const HalfedgeMesh& mesh, const CornerNormals& normals, const SurfaceOptions& options)
    : kind_(options.kind) {
  const std::size_t nf = mesh.face_count();
  face_count_ = nf;
  patches_.reset(allocate_patches(nf));
  const std::vector<std::uint8_t> fold = folded_panels(mesh, normals, folded_corners_);
  tbb::combinable<std::size_t> creases;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t fi = range.begin(); fi != range.end(); ++fi)
      creases.local() += build_patch(mesh, normals, fold, Face{std::uint32_t(fi)}, options);
  });
  crease_edges_ = creases.combine([](std::size_t x, std::size_t y) { return x + y; }) / 2;  // seen from both faces
}

std::size_t Png1Surface::build_patch(const HalfedgeMesh& mesh, const CornerNormals& normals,
                                     const std::vector<std::uint8_t>& fold, Face f, const SurfaceOptions& options) {
  Patch& p = *new (&patches_[f.idx()]) Patch;
  const auto& cv = mesh.corners(f);
  p.orientation = mesh.flipped(f) ? -1.0 : 1.0;
  Vec3 P[3], N[3];
  for (int i = 0; i < 3; ++i) {
    P[i] = mesh.position(cv[i]);
    N[i] = patch_normal(mesh, normals, fold, f, i);
    p.corner[i] = P[i];
  }
  const Vec3 flat = p.orientation * normalize(cross(P[1] - P[0], P[2] - P[0]));
  const EdgeData edges = edge_data(mesh, normals, fold, f, N, flat, options);
  p.creases = edges.creases;
  // Boundary tangent points t_ab (next to a toward b) for every ordered corner pair.
  Vec3 T[3][3];
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3;
    T[a][b] = boundary_tangent(P[a], P[b], N[a], edges.other_at(k, 0));
    T[b][a] = boundary_tangent(P[b], P[a], N[b], edges.other_at(k, 1));
  }
  sub_patch_rows(kind_, P, N, T, edges.normal, flat, p.a, p.b);
  return std::size_t(std::popcount(unsigned(edges.creases)));
}

namespace {

// The patch at one point with its partial derivatives in the barycentrics (l0, l1, l2), up to
// `order`: S, dS/dl_m (d[m]) and d2S/dl_m dl_n (dd[m][n], symmetric).
//
// S = sum_I B_I(l) c_I(l), B_I the cubic Bernstein polynomials; the corners are fixed, each
// tangent point c_T = X + omega(l_v) (Y - X) moves with one coordinate l_v, and the interior point
// is the blend b111 = sum over edges of W I. The product rule then splits every partial into the
// polynomial's (fixed control points: sums of the quadratic / linear Bernstein polynomials times
// control points, as in de Casteljau) and the moving points' (their partials times B_I and its
// partials). Written out per term so that the compiler keeps everything in registers.
//
// V is Vec3 for the patch itself, or double for one component of it: the same formulas applied
// to the control points' components along a fixed vector (shape() takes the second partials'
// normal components that way, a third of the work of the full vectors).
// Barycentrics by value: the partials are written through pointers that could otherwise alias them.
using Bary = std::array<double, 3>;

template <class V>
struct Jet {
  V S{}, d[3]{}, dd[3][3]{};
};

// The patch's control data (corners and the per-edge sub-patch rows), as vectors or components.
template <class V>
struct PatchData {
  std::array<V, 3> corner;
  std::array<std::array<V, 3>, 3> a, b;
};

struct Omega {
  double w, w1, w2;  // omega(s) and its first two derivatives
};
template <int order>
Omega omega_jet(double s) noexcept {
  const double r = 1 - s, inv = 1.0 / (r * r + s * s);
  Omega o{s * s * inv, 0.0, 0.0};  // omega(s) = s^2 / ((1 - s)^2 + s^2)
  if constexpr (order >= 1) o.w1 = 2 * s * r * inv * inv;
  if constexpr (order >= 2) o.w2 = (2 - 4 * s) * inv * inv - 4 * s * r * (4 * s - 2) * inv * inv * inv;
  return o;
}

// One edge's share W I of the interior point, edge (a, b) opposite corner c, and its partials.
// W = l_a l_b / sigma, I = (p A1 + q B1) / h, p = (1 - l_b) l_a, q = (1 - l_a) l_b,
// h = l_a + l_b - 2 l_a l_b; W is 0/0 only at the corners and 1/h is singular only at corner c,
// where W = 0: there the term (weighted by 6 l0 l1 l2, which vanishes with its first partials) is
// left out.
// `inv_sigma` is 1 / sigma, shared by the three edges.
template <int order, int a, int b, int c, class V>
void add_interior_term(const V& A1, const V& B1, const Bary l, double sigma, double inv_sigma, V& value, V d[3],
                       V dd[3][3]) noexcept {
  const double h = l[a] + l[b] - 2 * l[a] * l[b];
  if (!(std::abs(sigma) > 1e-300) || !(std::abs(h) > 1e-300)) return;
  const double inv_h = 1.0 / h;
  const double W = l[a] * l[b] * inv_sigma;
  const double p = (1 - l[b]) * l[a], q = (1 - l[a]) * l[b];
  const V I = (p * A1 + q * B1) * inv_h;
  value += W * I;
  if constexpr (order >= 1) {
    const double s2 = inv_sigma * inv_sigma;
    double dW[3];
    dW[a] = l[b] * l[b] * l[c] * s2;
    dW[b] = l[a] * l[a] * l[c] * s2;
    dW[c] = -l[a] * l[b] * (l[a] + l[b]) * s2;
    // dI along l_a and l_b (I does not depend on l_c).
    const V dIa = ((1 - l[b]) * A1 - l[b] * B1 - (1 - 2 * l[b]) * I) * inv_h;
    const V dIb = (-l[a] * A1 + (1 - l[a]) * B1 - (1 - 2 * l[a]) * I) * inv_h;
    d[a] += dW[a] * I + W * dIa;
    d[b] += dW[b] * I + W * dIb;
    d[c] += dW[c] * I;
    if constexpr (order >= 2) {
      const double s3 = s2 * inv_sigma;
      const double ds[3] = {l[1] + l[2], l[0] + l[2], l[0] + l[1]};  // d sigma / d l_m
      double ddW[3][3];
      ddW[a][a] = -2 * l[b] * l[b] * l[c] * ds[a] * s3;
      ddW[b][b] = -2 * l[a] * l[a] * l[c] * ds[b] * s3;
      ddW[c][c] = 2 * l[a] * l[b] * (l[a] + l[b]) * ds[c] * s3;
      ddW[a][b] = 2 * l[b] * l[c] * s2 - 2 * l[b] * l[b] * l[c] * ds[b] * s3;
      ddW[a][c] = l[b] * l[b] * s2 - 2 * l[b] * l[b] * l[c] * ds[c] * s3;
      ddW[b][c] = l[a] * l[a] * s2 - 2 * l[a] * l[a] * l[c] * ds[c] * s3;
      // Second partials of I: h_aa = h_bb = 0, p_ab = q_ab = -1, h_ab = -2; dh_a = 1 - 2 l_b, dh_b = 1 - 2 l_a.
      const double ha = 1 - 2 * l[b], hb = 1 - 2 * l[a];
      const V ddIaa = (-2 * ha) * dIa * inv_h;
      const V ddIbb = (-2 * hb) * dIb * inv_h;
      const V ddIab = (-1.0 * A1 - B1 - ha * dIb - hb * dIa + 2.0 * I) * inv_h;
      constexpr int ab0 = std::min(a, b), ab1 = std::max(a, b), ac0 = std::min(a, c), ac1 = std::max(a, c);
      constexpr int bc0 = std::min(b, c), bc1 = std::max(b, c);
      dd[a][a] += ddW[a][a] * I + 2 * dW[a] * dIa + W * ddIaa;
      dd[b][b] += ddW[b][b] * I + 2 * dW[b] * dIb + W * ddIbb;
      dd[c][c] += ddW[c][c] * I;
      dd[ab0][ab1] += ddW[a][b] * I + dW[a] * dIb + dW[b] * dIa + W * ddIab;
      dd[ac0][ac1] += ddW[a][c] * I + dW[c] * dIa;
      dd[bc0][bc1] += ddW[b][c] * I + dW[c] * dIb;
    }
  }
}

// The tangent point next to corner x toward corner y, c = X + omega(l_v) (Y - X), v the third
// corner: its Bernstein weight 3 l_x^2 l_y does not depend on l_v. `o` is omega's jet at l_v
// (each coordinate's serves two tangent points).
template <int order, int x, int y, int v, class V>
void add_tangent_term(const Omega& o, const V& X, const V& Y, const Bary l, V d[3], V dd[3][3], V& cp) noexcept {
  const V diff = Y - X;
  cp = X + o.w * diff;
  if constexpr (order >= 1) {
    const V d1 = o.w1 * diff;
    const double B = 3 * l[x] * l[x] * l[y];
    d[v] += B * d1;
    if constexpr (order >= 2) {
      dd[v][v] += B * (o.w2 * diff);
      dd[std::min(x, v)][std::max(x, v)] += (6 * l[x] * l[y]) * d1;
      dd[std::min(y, v)][std::max(y, v)] += (3 * l[x] * l[x]) * d1;
    }
  }
}

template <int order, class V>
Jet<V> patch_jet(const std::array<V, 3>& corner, const std::array<std::array<V, 3>, 3>& A,
                 const std::array<std::array<V, 3>, 3>& B, const Bary l) noexcept {
  Jet<V> j;
  // The control points at l: corners, tangent points (slot names cIJK: exponents of l0, l1, l2).
  // Edge k = (a, b) opposite c: t_ac = A[k][0] -> B[k][0] with omega(l_b), t_bc = B[k][2] -> A[k][2]
  // with omega(l_a).
  V c210{}, c120{}, c021{}, c012{}, c102{}, c201{}, c111{};
  const Omega o0 = omega_jet<order>(l[0]), o1 = omega_jet<order>(l[1]), o2 = omega_jet<order>(l[2]);
  add_tangent_term<order, 0, 2, 1>(o1, A[0][0], B[0][0], l, j.d, j.dd, c201);  // edge 0: t_02
  add_tangent_term<order, 1, 2, 0>(o0, B[0][2], A[0][2], l, j.d, j.dd, c021);  //         t_12
  add_tangent_term<order, 1, 0, 2>(o2, A[1][0], B[1][0], l, j.d, j.dd, c120);  // edge 1: t_10
  add_tangent_term<order, 2, 0, 1>(o1, B[1][2], A[1][2], l, j.d, j.dd, c102);  //         t_20
  add_tangent_term<order, 2, 1, 0>(o0, A[2][0], B[2][0], l, j.d, j.dd, c012);  // edge 2: t_21
  add_tangent_term<order, 0, 1, 2>(o2, B[2][2], A[2][2], l, j.d, j.dd, c210);  //         t_01
  // The interior point; its partials go straight into the surface's with weight B111 = 6 l0 l1 l2.
  const double sigma = l[0] * l[1] + l[1] * l[2] + l[2] * l[0], inv_sigma = 1.0 / sigma;
  V db111[3]{}, ddb111[3][3]{};
  add_interior_term<order, 0, 1, 2>(A[0][1], B[0][1], l, sigma, inv_sigma, c111, db111, ddb111);
  add_interior_term<order, 1, 2, 0>(A[1][1], B[1][1], l, sigma, inv_sigma, c111, db111, ddb111);
  add_interior_term<order, 2, 0, 1>(A[2][1], B[2][1], l, sigma, inv_sigma, c111, db111, ddb111);
  const V &c300 = corner[0], &c030 = corner[1], &c003 = corner[2];
  const double a = l[0], b = l[1], c = l[2];
  const double aa = a * a, bb = b * b, cc = c * c, ab = a * b, bc = b * c, ac = a * c;
  j.S = (aa * a) * c300 + (bb * b) * c030 + (cc * c) * c003 +
        3.0 * ((aa * b) * c210 + (ab * b) * c120 + (bb * c) * c021 + (b * cc) * c012 + (a * cc) * c102 +
               (aa * c) * c201) +
        (6.0 * ab * c) * c111;
  if constexpr (order >= 1) {
    const double B111 = 6 * ab * c;
    j.d[0] += 3.0 * (aa * c300 + bb * c120 + cc * c102 + (2 * ab) * c210 + (2 * ac) * c201 + (2 * bc) * c111) +
              B111 * db111[0];
    j.d[1] += 3.0 * (aa * c210 + bb * c030 + cc * c012 + (2 * ab) * c120 + (2 * ac) * c111 + (2 * bc) * c021) +
              B111 * db111[1];
    j.d[2] += 3.0 * (aa * c201 + bb * c021 + cc * c003 + (2 * ab) * c111 + (2 * ac) * c102 + (2 * bc) * c012) +
              B111 * db111[2];
    if constexpr (order >= 2) {
      const double dB111[3] = {6 * bc, 6 * ac, 6 * ab};
      j.dd[0][0] += 6.0 * (a * c300 + b * c210 + c * c201);
      j.dd[1][1] += 6.0 * (a * c120 + b * c030 + c * c021);
      j.dd[2][2] += 6.0 * (a * c102 + b * c012 + c * c003);
      j.dd[0][1] += 6.0 * (a * c210 + b * c120 + c * c111);
      j.dd[0][2] += 6.0 * (a * c201 + b * c111 + c * c102);
      j.dd[1][2] += 6.0 * (a * c111 + b * c021 + c * c012);
      for (int m = 0; m < 3; ++m)
        for (int n = m; n < 3; ++n) j.dd[m][n] += dB111[m] * db111[n] + dB111[n] * db111[m] + B111 * ddb111[m][n];
      j.dd[1][0] = j.dd[0][1];
      j.dd[2][0] = j.dd[0][2];
      j.dd[2][1] = j.dd[1][2];
    }
  }
  return j;
}

}  // namespace

SurfaceSample Png1Surface::eval(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  const Jet<Vec3> j = patch_jet<1>(p.corner, p.a, p.b, bary);
  SurfaceSample out;
  out.position = j.S;
  out.du = j.d[1] - j.d[0];
  out.dv = j.d[2] - j.d[0];
  out.normal = unit_normal(f, bary, out.du, out.dv, cross(out.du, out.dv));
  return out;
}

namespace {

// v scaled to a largest component of 1 (zero if v is zero or not finite): cross products and
// norms of such vectors neither overflow nor underflow.
Vec3 rescaled(const Vec3& v) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  return m > 0.0 && std::isfinite(m) ? v / m : Vec3{};
}

// The unit normal of the plane of a and b, or zero where they are (nearly) parallel.
Vec3 plane_normal(const Vec3& a, const Vec3& b) {
  const Vec3 u = rescaled(a), w = rescaled(b), n = cross(u, w);
  const double len = norm(n);
  return len > 1e-14 * norm(u) * norm(w) && std::isfinite(len) ? n / len : Vec3{};
}

}  // namespace

Vec3 Png1Surface::unit_normal(Face f, const std::array<double, 3>& l, const Vec3& du, const Vec3& dv,
                              const Vec3& n) const noexcept {
  const Patch& p = patches_[f.idx()];
  const double len = norm(n), scale = norm2(du) + norm2(dv);
  if (len > 1e-14 * scale && std::isfinite(len) && std::isfinite(scale)) return p.orientation * (n / len);
  // Rescaled (tangent vectors too large or too small to square), then inside the face.
  Vec3 m = plane_normal(du, dv);
  for (const double k : {1e-7, 1e-5, 1e-3}) {
    if (norm2(m) > 0.0) return p.orientation * m;
    const std::array<double, 3> in{(1 - k) * l[0] + k / 3, (1 - k) * l[1] + k / 3, (1 - k) * l[2] + k / 3};
    const Jet<Vec3> j = patch_jet<1>(p.corner, p.a, p.b, in);
    m = plane_normal(j.d[1] - j.d[0], j.d[2] - j.d[0]);
  }
  if (norm2(m) > 0.0) return p.orientation * m;
  const Vec3 flat = plane_normal(p.corner[1] - p.corner[0], p.corner[2] - p.corner[0]);
  return norm2(flat) > 0.0 ? p.orientation * flat : Vec3{0.0, 0.0, 1.0};
}

std::array<Vec3, 4> Png1Surface::edge_curve(Face f, int k) const noexcept {
  // patch_jet's tangent points at l_v = 0, v the corner opposite the edge: edge 0 -> 1 has
  // t_01 = B[2][2], t_10 = A[1][0]; edge 1 -> 2 has t_12 = B[0][2], t_21 = A[2][0]; edge 2 -> 0 has
  // t_20 = B[1][2], t_02 = A[0][0].
  const Patch& p = patches_[f.idx()];
  const int next = (k + 1) % 3, after = (k + 2) % 3;
  return {p.corner[k], p.b[after][2], p.a[next][0], p.corner[next]};
}

Vec3 Png1Surface::position(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  return patch_jet<0>(p.corner, p.a, p.b, bary).S;
}

Png1Surface::ShapeSample Png1Surface::shape(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  const Bary l = bary;
  // At a corner the interior point's limit depends on the direction of approach (the patch is
  // only C1 there): no second derivatives; difference the normal along rays into the face.
  if (!(std::abs(l[0] * l[1] + l[1] * l[2] + l[2] * l[0]) > 1e-300)) return shape_by_differences(f, bary);
  // The sample, then the second fundamental form II = N . S_ij from the second partials'
  // normal components, and dN from Weingarten's equations: [N_u N_v] = -[S_u S_v] G^-1 II.
  const Jet<Vec3> j = patch_jet<1>(p.corner, p.a, p.b, l);
  ShapeSample out;
  SurfaceSample& s = out.sample;
  s.position = j.S;
  s.du = j.d[1] - j.d[0];
  s.dv = j.d[2] - j.d[0];
  const Vec3 n = cross(s.du, s.dv);
  const double len = norm(n);
  s.normal = unit_normal(f, l, s.du, s.dv, n);
  const Vec3& N = s.normal;
  PatchData<double> along;
  for (int i = 0; i < 3; ++i) {
    along.corner[i] = dot(p.corner[i], N);
    for (int k = 0; k < 3; ++k) along.a[i][k] = dot(p.a[i][k], N), along.b[i][k] = dot(p.b[i][k], N);
  }
  const Jet<double> jn = patch_jet<2>(along.corner, along.a, along.b, l);
  const double L = jn.dd[1][1] - 2.0 * jn.dd[0][1] + jn.dd[0][0];
  const double Nn = jn.dd[2][2] - 2.0 * jn.dd[0][2] + jn.dd[0][0];
  const double M = jn.dd[1][2] - jn.dd[0][1] - jn.dd[0][2] + jn.dd[0][0];
  const Gram2 g(s.du, s.dv);
  // G^-1 II column by column: the chart coordinates of -N_u and -N_v.
  const auto [w11, w21] = g.solve(L, M);
  const auto [w12, w22] = g.solve(M, Nn);
  out.normal_u = -(w11 * s.du + w21 * s.dv);
  out.normal_v = -(w12 * s.du + w22 * s.dv);
  if (!(len > 1e-14 * (g.g11 + g.g22)) || !g.invertible() || !is_finite(out.normal_u) || !is_finite(out.normal_v))
    out.normal_u = out.normal_v = Vec3{};
  return out;
}

Png1Surface::ShapeSample Png1Surface::shape_by_differences(Face f, const std::array<double, 3>& l) const noexcept {
  ShapeSample out;
  out.sample = eval(f, l);
  // Differences of the analytic normal along two of the three edge directions of the chart,
  // each with a stencil that stays inside the face (central, else one-sided second order): at
  // every point of the closed triangle two directions have one. Edge directions in (u, v):
  // corner 0 -> 1 is (1, 0), 0 -> 2 is (0, 1), 1 -> 2 is (-1, 1).
  constexpr double step = 1e-5;
  static constexpr double dir_bary[3][3] = {{-1, 1, 0}, {-1, 0, 1}, {0, -1, 1}};
  static constexpr double dir_chart[3][2] = {{1, 0}, {0, 1}, {-1, 1}};
  auto point = [&](int d, double k) {
    return std::array<double, 3>{l[0] + k * step * dir_bary[d][0], l[1] + k * step * dir_bary[d][1],
                                 l[2] + k * step * dir_bary[d][2]};
  };
  auto inside = [](const std::array<double, 3>& x) { return x[0] >= 0.0 && x[1] >= 0.0 && x[2] >= 0.0; };
  Vec3 derivative[2];
  double chart[2][2];
  int found = 0;
  for (int d = 0; d < 3 && found < 2; ++d) {
    Vec3 dn;
    if (inside(point(d, 1)) && inside(point(d, -1)))
      dn = (eval(f, point(d, 1)).normal - eval(f, point(d, -1)).normal) / (2 * step);
    else if (inside(point(d, 2)))
      dn = (-3.0 * out.sample.normal + 4.0 * eval(f, point(d, 1)).normal - eval(f, point(d, 2)).normal) / (2 * step);
    else if (inside(point(d, -2)))
      dn = (3.0 * out.sample.normal - 4.0 * eval(f, point(d, -1)).normal + eval(f, point(d, -2)).normal) / (2 * step);
    else
      continue;
    derivative[found] = dn;
    chart[found][0] = dir_chart[d][0];
    chart[found][1] = dir_chart[d][1];
    ++found;
  }
  if (found < 2) return out;  // unreachable for l in the closed triangle
  // Solve for the chart partials N_u, N_v from the two directional derivatives.
  const double det = chart[0][0] * chart[1][1] - chart[0][1] * chart[1][0];
  out.normal_u = (chart[1][1] * derivative[0] - chart[0][1] * derivative[1]) / det;
  out.normal_v = (chart[0][0] * derivative[1] - chart[1][0] * derivative[0]) / det;
  return out;
}

Vec3 Png1Surface::ShapeSample::normal_derivative(const Vec3& t) const noexcept {
  const Gram2 g(sample.du, sample.dv);
  if (!g.invertible()) return Vec3{};
  const auto [cu, cv] = g.solve(dot(sample.du, t), dot(sample.dv, t));
  return cu * normal_u + cv * normal_v;
}

Vec3 Png1Surface::normal_derivative(Face f, const std::array<double, 3>& l, const Vec3& t) const noexcept {
  return shape(f, l).normal_derivative(t);
}

SurfacePoint map_across_edge(const HalfedgeMesh& mesh, Halfedge h, const SurfacePoint& p) {
  const Face f = mesh.face(h);
  const Vertex va = mesh.tail(h), vb = mesh.tip(h);
  const Face g = mesh.face(HalfedgeMesh::twin(h));
  SurfacePoint q{g, {0.0, 0.0, 0.0}};
  const double la = p.bary[mesh.corner(f, va)], lb = p.bary[mesh.corner(f, vb)];
  q.bary[mesh.corner(g, va)] = la / (la + lb);
  q.bary[mesh.corner(g, vb)] = lb / (la + lb);
  return q;
}

}  // namespace geotrace
