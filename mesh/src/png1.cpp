#include "geotrace/mesh/png1.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <new>

namespace geotrace {

namespace {

// Control point slots of the cubic: the corners, then t_ac "next to corner a toward corner c".
enum : int { c300, c030, c003, c210, c120, c021, c012, c102, c201, c111 };
constexpr int exponents[10][3] = {{3, 0, 0}, {0, 3, 0}, {0, 0, 3}, {2, 1, 0}, {1, 2, 0},
                                  {0, 2, 1}, {0, 1, 2}, {1, 0, 2}, {2, 0, 1}, {1, 1, 1}};
constexpr double multinomial[10] = {1, 1, 1, 3, 3, 3, 3, 3, 3, 6};
// tangent_slot[a][c]: the slot of the tangent point next to corner a toward corner c.
constexpr int tangent_slot[3][3] = {{-1, c210, c201}, {c120, -1, c021}, {c102, c012, -1}};

double omega(double s) noexcept { return s * s / ((1 - s) * (1 - s) + s * s); }
double omega_prime(double s) noexcept {
  const double d = (1 - s) * (1 - s) + s * s;
  return 2 * s * (1 - s) / (d * d);
}
// d/ds of 2 s (1 - s) / d^2 with d = (1 - s)^2 + s^2, d' = 4 s - 2.
double omega_second(double s) noexcept {
  const double d = (1 - s) * (1 - s) + s * s;
  return (2 - 4 * s) / (d * d) - 4 * s * (1 - s) * (4 * s - 2) / (d * d * d);
}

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

}  // namespace

Png1Surface::Patch* Png1Surface::allocate_patches(std::size_t n) {
  return static_cast<Patch*>(::operator new[](std::max<std::size_t>(n, 1) * sizeof(Patch), std::align_val_t(alignof(Patch))));
}

void Png1Surface::FreePatches::operator()(Patch* p) const noexcept {
  ::operator delete[](p, std::align_val_t(alignof(Patch)));
}

Png1Surface::Png1Surface(const HalfedgeMesh& mesh, const CornerNormals& normals, const SurfaceOptions& options)
    : kind_(options.kind) {
  const std::size_t nf = mesh.face_count();
  face_count_ = nf;
  patches_.reset(allocate_patches(nf));
  tbb::combinable<std::size_t> folded, creases;
  // Pass 1: the corner normals the patches use. A corner whose PN panel folds (its two tangent
  // points leave the corner on the wrong side of the normal) takes its face's flat normal, in
  // that face only; the neighbours see it below and treat the shared edge as a crease, so the
  // boundary curve stays shared.
  std::vector<std::uint8_t> fold(3 * nf);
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
  // The normal a corner's patch uses: its face's own normal where the corner folds.
  auto corner_normal = [&](Face f, int i) { return fold[3 * f.idx() + i] ? mesh.face_normal(f) : normals.at(f, i); };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t fi = range.begin(); fi != range.end(); ++fi) {
      const Face f{std::uint32_t(fi)};
      Patch& p = *new (&patches_[fi]) Patch;
      const auto& cv = mesh.corners(f);
      p.orientation = mesh.flipped(f) ? -1.0 : 1.0;
      Vec3 P[3], N[3];
      for (int i = 0; i < 3; ++i) {
        P[i] = mesh.position(cv[i]);
        N[i] = corner_normal(f, i);
        p.corner[i] = P[i];
      }
      const Vec3 flat = p.orientation * normalize(cross(P[1] - P[0], P[2] - P[0]));
      // Per edge k = (a, b): the neighbour's normals at a and b where they differ from ours
      // (a crease), and the edge-plane normal m_e.
      const Vec3* other[3][2] = {};
      Vec3 other_storage[3][2];
      Vec3 edge_normal[3];
      for (int k = 0; k < 3; ++k) {
        const int a = k, b = (k + 1) % 3;
        const Halfedge h = mesh.corner_halfedge(f, mesh.flipped(f) ? b : a);  // runs between a and b
        const Halfedge t = HalfedgeMesh::twin(h);
        Vec3 m = normalize(N[a] + N[b]);
        bool crease = false;
        if (!mesh.is_exterior(t)) {
          const Face g = mesh.face(t);
          const int ga = mesh.corners(g)[0] == cv[a] ? 0 : (mesh.corners(g)[1] == cv[a] ? 1 : 2);
          const int gb = mesh.corners(g)[0] == cv[b] ? 0 : (mesh.corners(g)[1] == cv[b] ? 1 : 2);
          const Vec3 ng[2] = {corner_normal(g, ga), corner_normal(g, gb)};
          for (int e = 0; e < 2; ++e) {
            if (!parallel(ng[e], N[e == 0 ? a : b])) {
              other_storage[k][e] = ng[e];
              other[k][e] = &other_storage[k][e];
              crease = true;
            }
          }
          if (options.edge_normal == EdgeNormal::faces && !crease) {
            const double s = mesh.twisted(HalfedgeMesh::edge(h)) ? -1.0 : 1.0;
            const Vec3 mf = normalize(mesh.face_normal(f) + s * mesh.face_normal(g));
            if (norm2(mf) > 0.0) m = mf;
          }
        }
        creases.local() += crease;  // each crease edge is seen from both its faces
        if (crease) p.creases |= std::uint8_t(1u << k);
        if (!(norm2(m) > 0.0)) m = flat;
        edge_normal[k] = m;
      }
      // Boundary tangent points t_ab (next to a toward b) for every ordered corner pair.
      Vec3 T[3][3];
      for (int k = 0; k < 3; ++k) {
        const int a = k, b = (k + 1) % 3;
        T[a][b] = boundary_tangent(P[a], P[b], N[a], other[k][0]);
        T[b][a] = boundary_tangent(P[b], P[a], N[b], other[k][1]);
      }
      const Vec3 E = (T[0][1] + T[1][0] + T[1][2] + T[2][1] + T[2][0] + T[0][2]) / 6.0;
      const Vec3 b111_pn = E + (E - (P[0] + P[1] + P[2]) / 3.0) / 2.0;
      for (int k = 0; k < 3; ++k) {
        const int a = k, b = (k + 1) % 3, c = (k + 2) % 3;
        auto& A = p.a[k];
        auto& B = p.b[k];
        if (kind_ == SurfaceKind::pn) {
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
  });
  folded_corners_ = folded.combine([](std::size_t x, std::size_t y) { return x + y; });
  crease_edges_ = creases.combine([](std::size_t x, std::size_t y) { return x + y; }) / 2;
}

namespace {

// The interior point's blend for edge (a, b, c): W = l_a l_b / sigma and I = (p A1 + q B1) / h
// with p = (1 - l_b) l_a, q = (1 - l_a) l_b, h = l_a + l_b - 2 l_a l_b, and their first partials
// in (l0, l1, l2) (p, q and h do not depend on l_c).
struct EdgeBlend {
  double W, p, q, h;
  double dW[3], dp[3] = {}, dq[3] = {}, dh[3] = {};
  EdgeBlend(const double l[3], int a, int b, int c, double sigma)
      : W(l[a] * l[b] / sigma), p((1 - l[b]) * l[a]), q((1 - l[a]) * l[b]), h(l[a] + l[b] - 2 * l[a] * l[b]) {
    const double s2 = sigma * sigma;
    dW[a] = l[b] * l[b] * l[c] / s2;
    dW[b] = l[a] * l[a] * l[c] / s2;
    dW[c] = -l[a] * l[b] * (l[a] + l[b]) / s2;
    dp[a] = 1 - l[b];
    dp[b] = -l[a];
    dq[a] = -l[b];
    dq[b] = 1 - l[a];
    dh[a] = 1 - 2 * l[b];
    dh[b] = 1 - 2 * l[a];
  }
};

// The ten control points at l and, when `partials` is set, their partial derivatives in l0, l1, l2.
template <bool with_partials>
void control_points(const std::array<Vec3, 3>& corner, const std::array<std::array<Vec3, 3>, 3>& A,
                    const std::array<std::array<Vec3, 3>, 3>& B, const double l[3], Vec3 cp[10], Vec3 dcp[10][3]) {
  for (int i = 0; i < 3; ++i) cp[i] = corner[i];
  Vec3 b111{};
  Vec3 db111[3] = {};
  const double sigma = l[0] * l[1] + l[1] * l[2] + l[2] * l[0];
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3, c = (k + 2) % 3;
    const double wa = omega(l[b]), wb = omega(l[a]);
    cp[tangent_slot[a][c]] = (1 - wa) * A[k][0] + wa * B[k][0];
    cp[tangent_slot[b][c]] = (1 - wb) * B[k][2] + wb * A[k][2];
    if constexpr (with_partials) {
      for (int m = 0; m < 3; ++m) dcp[tangent_slot[a][c]][m] = dcp[tangent_slot[b][c]][m] = Vec3{};
      dcp[tangent_slot[a][c]][b] = omega_prime(l[b]) * (B[k][0] - A[k][0]);
      dcp[tangent_slot[b][c]][a] = omega_prime(l[a]) * (A[k][2] - B[k][2]);
    }
    // Interior point: sum over edges of W * I, W = l_a l_b / sigma, I = (p A1 + q B1) / h.
    // W is 0/0 only at the corners and 1/h is singular only at corner c, where W = 0; there the
    // term (weighted by 6 l0 l1 l2, which vanishes with its first partials) is left out.
    const double h = l[a] + l[b] - 2 * l[a] * l[b];
    if (!(std::abs(sigma) > 1e-300) || !(std::abs(h) > 1e-300)) continue;
    const EdgeBlend e(l, a, b, c, sigma);
    const Vec3 I = (e.p * A[k][1] + e.q * B[k][1]) / h;
    b111 += e.W * I;
    if constexpr (with_partials) {
      for (int m = 0; m < 3; ++m) {
        const Vec3 dI = (e.dp[m] * A[k][1] + e.dq[m] * B[k][1]) / h - (e.dh[m] / h) * I;
        db111[m] += e.dW[m] * I + e.W * dI;
      }
    }
  }
  cp[c111] = b111;
  if constexpr (with_partials) {
    for (int i = 0; i < 3; ++i)
      for (int m = 0; m < 3; ++m) dcp[i][m] = Vec3{};
    for (int m = 0; m < 3; ++m) dcp[c111][m] = db111[m];
  }
}

// Second partials of the control points in (l0, l1, l2): each tangent point depends on one
// coordinate (d2 along it in `tangent`, its index in `tangent_var`); the interior point on all.
struct ControlSecond {
  Vec3 tangent[10];
  int tangent_var[10];
  Vec3 interior[3][3];
};

void control_second(const std::array<std::array<Vec3, 3>, 3>& A, const std::array<std::array<Vec3, 3>, 3>& B,
                    const double l[3], ControlSecond& out) {
  for (int i = 0; i < 10; ++i) out.tangent_var[i] = -1;
  for (int m = 0; m < 3; ++m)
    for (int n = 0; n < 3; ++n) out.interior[m][n] = Vec3{};
  const double sigma = l[0] * l[1] + l[1] * l[2] + l[2] * l[0];
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3, c = (k + 2) % 3;
    out.tangent[tangent_slot[a][c]] = omega_second(l[b]) * (B[k][0] - A[k][0]);
    out.tangent_var[tangent_slot[a][c]] = b;
    out.tangent[tangent_slot[b][c]] = omega_second(l[a]) * (A[k][2] - B[k][2]);
    out.tangent_var[tangent_slot[b][c]] = a;
    const double h = l[a] + l[b] - 2 * l[a] * l[b];
    if (!(std::abs(sigma) > 1e-300) || !(std::abs(h) > 1e-300)) continue;
    const EdgeBlend e(l, a, b, c, sigma);
    const double s2 = sigma * sigma, s3 = s2 * sigma;
    const double ds[3] = {l[1] + l[2], l[0] + l[2], l[0] + l[1]};  // d sigma / d l_m
    double ddW[3][3];
    ddW[a][a] = -2 * l[b] * l[b] * l[c] * ds[a] / s3;
    ddW[b][b] = -2 * l[a] * l[a] * l[c] * ds[b] / s3;
    ddW[c][c] = 2 * l[a] * l[b] * (l[a] + l[b]) * ds[c] / s3;
    ddW[a][b] = ddW[b][a] = 2 * l[b] * l[c] / s2 - 2 * l[b] * l[b] * l[c] * ds[b] / s3;
    ddW[a][c] = ddW[c][a] = l[b] * l[b] / s2 - 2 * l[b] * l[b] * l[c] * ds[c] / s3;
    ddW[b][c] = ddW[c][b] = l[a] * l[a] / s2 - 2 * l[a] * l[a] * l[c] * ds[c] / s3;
    // Mixed second partials in (a, b) only: p_ab = q_ab = -1, h_ab = -2.
    double ddp[3][3] = {}, ddq[3][3] = {}, ddh[3][3] = {};
    ddp[a][b] = ddp[b][a] = -1;
    ddq[a][b] = ddq[b][a] = -1;
    ddh[a][b] = ddh[b][a] = -2;
    const Vec3 I = (e.p * A[k][1] + e.q * B[k][1]) / h;
    Vec3 dI[3];
    for (int m = 0; m < 3; ++m) dI[m] = (e.dp[m] * A[k][1] + e.dq[m] * B[k][1] - e.dh[m] * I) / h;
    for (int m = 0; m < 3; ++m)
      for (int n = 0; n < 3; ++n) {
        const Vec3 ddI =
            (ddp[m][n] * A[k][1] + ddq[m][n] * B[k][1] - e.dh[m] * dI[n] - e.dh[n] * dI[m] - ddh[m][n] * I) / h;
        out.interior[m][n] += ddW[m][n] * I + e.dW[m] * dI[n] + e.dW[n] * dI[m] + e.W * ddI;
      }
  }
}

// l^e for e in 0..3 (ipow[i][e]).
struct Powers {
  double p[3][4];
  explicit Powers(const double l[3]) {
    for (int i = 0; i < 3; ++i) {
      p[i][0] = 1.0;
      p[i][1] = l[i];
      p[i][2] = l[i] * l[i];
      p[i][3] = p[i][2] * l[i];
    }
  }
  double monomial(const int e[3]) const { return p[0][e[0]] * p[1][e[1]] * p[2][e[2]]; }
};

}  // namespace

SurfaceSample Png1Surface::eval(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  const double l[3] = {bary[0], bary[1], bary[2]};
  Vec3 cp[10], dcp[10][3];
  control_points<true>(p.corner, p.a, p.b, l, cp, dcp);
  const Powers pw(l);
  Vec3 S, dS[3];
  for (int i = 0; i < 10; ++i) {
    const int* e = exponents[i];
    const double basis = multinomial[i] * pw.monomial(e);
    S += basis * cp[i];
    for (int m = 0; m < 3; ++m) {
      dS[m] += basis * dcp[i][m];
      if (e[m] == 0) continue;
      int em[3] = {e[0], e[1], e[2]};
      --em[m];
      dS[m] += (multinomial[i] * e[m] * pw.monomial(em)) * cp[i];
    }
  }
  SurfaceSample out;
  out.position = S;
  out.du = dS[1] - dS[0];
  out.dv = dS[2] - dS[0];
  out.normal = p.orientation * normalize(cross(out.du, out.dv));
  return out;
}

Vec3 Png1Surface::position(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  const double l[3] = {bary[0], bary[1], bary[2]};
  Vec3 cp[10];
  control_points<false>(p.corner, p.a, p.b, l, cp, nullptr);
  const Powers pw(l);
  Vec3 S;
  for (int i = 0; i < 10; ++i) S += (multinomial[i] * pw.monomial(exponents[i])) * cp[i];
  return S;
}

Png1Surface::ShapeSample Png1Surface::shape(Face f, const std::array<double, 3>& bary) const noexcept {
  // Second partials S_mn = sum_I B_I,mn c_I + B_I,m c_I,n + B_I,n c_I,m + B_I c_I,mn, then the
  // Weingarten-free derivative of the unit normal: with n = S_u x S_v, N = o n / |n|,
  // N_u = o (n_u - N (N . n_u)) / |n|, n_u = S_uu x S_v + S_u x S_uv (likewise for v).
  const Patch& p = patches_[f.idx()];
  const double l[3] = {bary[0], bary[1], bary[2]};
  // At a corner the interior point's limit depends on the direction of approach (the patch is
  // only C1 there): no second derivatives; difference the normal along rays into the face.
  if (!(std::abs(l[0] * l[1] + l[1] * l[2] + l[2] * l[0]) > 1e-300)) return shape_by_differences(f, bary);
  Vec3 cp[10], dcp[10][3];
  control_points<true>(p.corner, p.a, p.b, l, cp, dcp);
  ControlSecond second;
  control_second(p.a, p.b, l, second);
  const Powers pw(l);
  Vec3 S, dS[3], ddS[3][3];
  for (int i = 0; i < 10; ++i) {
    const int* e = exponents[i];
    const double basis = multinomial[i] * pw.monomial(e);
    S += basis * cp[i];
    double db[3] = {0, 0, 0};
    for (int m = 0; m < 3; ++m) {
      if (e[m] == 0) continue;
      int em[3] = {e[0], e[1], e[2]};
      --em[m];
      db[m] = multinomial[i] * e[m] * pw.monomial(em);
    }
    for (int m = 0; m < 3; ++m) {
      dS[m] += db[m] * cp[i] + basis * dcp[i][m];
      for (int n = m; n < 3; ++n) {
        double ddb = 0.0;
        int emn[3] = {e[0], e[1], e[2]};
        if (--emn[m] >= 0 && --emn[n] >= 0) ddb = multinomial[i] * e[m] * (e[n] - (m == n ? 1 : 0)) * pw.monomial(emn);
        Vec3 term = ddb * cp[i] + db[m] * dcp[i][n] + db[n] * dcp[i][m];
        if (i == c111)
          term += basis * second.interior[m][n];
        else if (second.tangent_var[i] == m && m == n)
          term += basis * second.tangent[i];
        ddS[m][n] += term;
      }
    }
  }
  for (int m = 0; m < 3; ++m)
    for (int n = 0; n < m; ++n) ddS[m][n] = ddS[n][m];
  ShapeSample out;
  SurfaceSample& s = out.sample;
  s.position = S;
  s.du = dS[1] - dS[0];
  s.dv = dS[2] - dS[0];
  const Vec3 n = cross(s.du, s.dv);
  const double len = norm(n);
  s.normal = p.orientation * (n / len);
  const Vec3 suu = ddS[1][1] - 2.0 * ddS[0][1] + ddS[0][0];
  const Vec3 svv = ddS[2][2] - 2.0 * ddS[0][2] + ddS[0][0];
  const Vec3 suv = ddS[1][2] - ddS[0][1] - ddS[0][2] + ddS[0][0];
  const Vec3 nu = cross(suu, s.dv) + cross(s.du, suv), nv = cross(suv, s.dv) + cross(s.du, svv);
  const Vec3 unit = n / len;
  out.normal_u = (p.orientation / len) * (nu - dot(unit, nu) * unit);
  out.normal_v = (p.orientation / len) * (nv - dot(unit, nv) * unit);
  if (!(len > 0.0) || !is_finite(out.normal_u) || !is_finite(out.normal_v)) out.normal_u = out.normal_v = Vec3{};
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
  const Vec3& du = sample.du;
  const Vec3& dv = sample.dv;
  const double g11 = dot(du, du), g12 = dot(du, dv), g22 = dot(dv, dv);
  const double det = g11 * g22 - g12 * g12;
  if (!(det > 0.0)) return Vec3{};
  const double r1 = dot(du, t), r2 = dot(dv, t);
  const double cu = (g22 * r1 - g12 * r2) / det, cv = (g11 * r2 - g12 * r1) / det;
  return cu * normal_u + cv * normal_v;
}

Vec3 Png1Surface::normal_derivative(Face f, const std::array<double, 3>& l, const Vec3& t) const noexcept {
  return shape(f, l).normal_derivative(t);
}

SurfacePoint map_across_edge(const HalfedgeMesh& mesh, Halfedge h, const SurfacePoint& p) noexcept {
  const Face f = mesh.face(h);
  const Vertex va = mesh.tail(h), vb = mesh.tip(h);
  const auto& cf = mesh.corners(f);
  const auto index_in = [](const std::array<Vertex, 3>& c, Vertex v) { return c[0] == v ? 0 : (c[1] == v ? 1 : 2); };
  const Face g = mesh.face(HalfedgeMesh::twin(h));
  const auto& cg = mesh.corners(g);
  SurfacePoint q{g, {0.0, 0.0, 0.0}};
  const double la = p.bary[index_in(cf, va)], lb = p.bary[index_in(cf, vb)];
  q.bary[index_in(cg, va)] = la / (la + lb);
  q.bary[index_in(cg, vb)] = lb / (la + lb);
  return q;
}

}  // namespace geotrace
