#include "geotrace/surface/png1.h"

#include <sys/mman.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <new>
#include <type_traits>
#include <vector>

#include "geotrace/mesh/gram.h"

namespace geotrace {

namespace {

// PN tangent point: P_a plus a third of the edge projected into the tangent plane of N_a.
Vec3 pn_tangent(const Vec3& pa, const Vec3& pb, const Vec3& na) { return (2.0 * pa + pb - dot(pb - pa, na) * na) / 3.0; }

// Is a before b in a fixed order of vectors (lexicographic)?
bool before(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// The shared boundary point t_ab of edge (a, b). At a crease end (the neighbour's normal at a
// differs from ours) it follows the crease line of the two normals. Both faces take the cross
// product in the same order of the two normals (not ours first), so they compute the same bits
// and turn it toward b alike: taken ours first, the two products differed in sign (and, with
// fused multiply-adds, in the last bits), and where the crease line is perpendicular to the edge
// the test of its side came out differently in the two faces, which then bent the shared edge
// curve apart (the C0 break of a PN surface, fuzz regression surface_off_crease_line_across_edge).
Vec3 boundary_tangent(const Vec3& pa, const Vec3& pb, const Vec3& na, const Vec3* na_other) {
  if (na_other) {
    Vec3 d = before(na, *na_other) ? cross(na, *na_other) : cross(*na_other, na);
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

// Pass 1 of the build: per face, its flags byte (Png1Surface::kFlipped, and kFoldedCorner << i
// where corner i's PN panel folds: its two tangent points leave the corner on the wrong side of
// the normal). Such a corner takes its face's flat normal, in that face only; the neighbours see
// it (patch_normal) and treat the shared edge as a crease, so the boundary curve stays shared.
std::uint8_t face_flags(const HalfedgeMesh& mesh, const CornerNormals& normals, Face f, std::uint8_t flipped_bit,
                        std::uint8_t folded_bit) {
  const auto& cv = mesh.corners(f);
  const double orientation = mesh.flipped(f) ? -1.0 : 1.0;
  const Vec3 P[3] = {mesh.position(cv[0]), mesh.position(cv[1]), mesh.position(cv[2])};
  std::uint8_t bits = mesh.flipped(f) ? flipped_bit : 0u;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const Vec3& n = normals.at(f, a);
    const double turn = orientation * dot(cross(pn_tangent(P[a], P[b], n) - P[a], pn_tangent(P[a], P[c], n) - P[a]), n);
    if (!(turn > 0.0)) bits |= std::uint8_t(folded_bit << a);
  }
  return bits;
}

void flag_faces(const HalfedgeMesh& mesh, const CornerNormals& normals, std::uint8_t flipped_bit, std::uint8_t folded_bit,
                std::vector<std::uint8_t>& flags) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count()), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t fi = range.begin(); fi != range.end(); ++fi)
      flags[fi] = face_flags(mesh, normals, Face{std::uint32_t(fi)}, flipped_bit, folded_bit);
  });
}

// Face f's flags byte during pass 2, which sets each face's crease bits while its neighbours
// read its folded-corner bits.
std::uint8_t load_flags(std::vector<std::uint8_t>& flags, Face f) {
  return std::atomic_ref<std::uint8_t>(flags[f.idx()]).load(std::memory_order_relaxed);
}

// What patch_normal needs of pass 1: its flags and which bit marks a folded corner 0.
struct Folds {
  std::vector<std::uint8_t>& flags;
  std::uint8_t corner0;
  bool at(Face f, int i) const { return (load_flags(flags, f) >> i) & corner0; }
};

// The normal a corner's patch uses: its face's own normal where the corner folds.
Vec3 patch_normal(const HalfedgeMesh& mesh, const CornerNormals& normals, const Folds& fold, Face f, int i) {
  return fold.at(f, i) ? mesh.face_normal(f) : normals.at(f, i);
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

EdgeData edge_data(const HalfedgeMesh& mesh, const CornerNormals& normals, const Folds& fold, Face f,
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
  // Fault the pages in ahead (Linux 5.14 and later; elsewhere the faults come one page at a time,
  // as before): for `geotrace info` on a million faces, 1.7-2.0 -> 0.9-1.2 s of system time on a
  // KVM guest, where each page fault is a trap. In 8 MB pieces on all threads rather than one
  // call: the surface phase of a million faces 0.616 -> 0.578 s, geotrace info 1.52-1.67 ->
  // 1.48-1.61 s (6 interleaved pairs, 5 faster). (Transparent huge pages, asked for with
  // MADV_HUGEPAGE, made a million-face build 3x slower in one run here: the kernel compacts
  // memory on the faults.)
#ifdef MADV_POPULATE_WRITE
  constexpr std::uintptr_t page = 4096, chunk = std::uintptr_t(8) << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  if (end > begin)
    tbb::parallel_for(std::uintptr_t(0), (end - begin + chunk - 1) / chunk, [&](std::uintptr_t i) {
      const auto from = begin + i * chunk, to = std::min(end, from + chunk);
      madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);  // a hint: failure is harmless
    });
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
  positions_ = mesh.positions();
  face_corners_ = mesh.face_corners();
  flags_.assign(nf, 0);
  patches_.reset(allocate_patches(nf));
  flag_faces(mesh, normals, kFlipped, kFoldedCorner, flags_);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t fi = range.begin(); fi != range.end(); ++fi) build_patch(mesh, normals, Face{std::uint32_t(fi)}, options);
  });
  count_flags();
}

void Png1Surface::rebuild(const HalfedgeMesh& mesh, const CornerNormals& normals, std::span<const Face> faces,
                          const SurfaceOptions& options) {
  // Pass 1 for all the faces before pass 2 for any: a face's creases read its neighbours' fold
  // bits, and every neighbour whose patch normals can have changed is in the list too.
  for (const Face f : faces) flags_[f.idx()] = face_flags(mesh, normals, f, kFlipped, kFoldedCorner);
  for (const Face f : faces) {
    patches_[f.idx()].~Patch();
    build_patch(mesh, normals, f, options);
  }
  count_flags();
}

void Png1Surface::count_flags() noexcept {
  folded_corners_ = 0;
  std::size_t crease_sides = 0;
  for (const std::uint8_t bits : flags_) {
    folded_corners_ += std::size_t(std::popcount(unsigned(bits / kFoldedCorner) & 7u));
    crease_sides += std::size_t(std::popcount(unsigned(bits) & 7u));
  }
  crease_edges_ = crease_sides / 2;  // seen from both faces
}

void Png1Surface::build_patch(const HalfedgeMesh& mesh, const CornerNormals& normals, Face f,
                                     const SurfaceOptions& options) {
  const Folds fold{flags_, kFoldedCorner};
  Patch& p = *new (&patches_[f.idx()]) Patch;
  const auto& cv = mesh.corners(f);
  const double orientation = mesh.flipped(f) ? -1.0 : 1.0;
  Vec3 P[3], N[3];
  for (int i = 0; i < 3; ++i) {
    P[i] = mesh.position(cv[i]);
    N[i] = patch_normal(mesh, normals, fold, f, i);
  }
  const Vec3 flat = orientation * normalize(cross(P[1] - P[0], P[2] - P[0]));
  const EdgeData edges = edge_data(mesh, normals, fold, f, N, flat, options);
  std::atomic_ref<std::uint8_t>(flags_[f.idx()]).fetch_or(edges.creases, std::memory_order_relaxed);
  // Boundary tangent points t_ab (next to a toward b) for every ordered corner pair.
  Vec3 T[3][3];
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3;
    T[a][b] = boundary_tangent(P[a], P[b], N[a], edges.other_at(k, 0));
    T[b][a] = boundary_tangent(P[b], P[a], N[b], edges.other_at(k, 1));
  }
  sub_patch_rows(kind_, P, N, T, edges.normal, flat, p.a, p.b);
}

namespace {

// The patch at one point with its partial derivatives in the chart (u, v) = (l1, l2), l0 = 1 - u - v:
// S, S_u and S_v (order >= 1), and for the shape operator the normal components of the second
// partials, N . S_uu, N . S_uv, N . S_vv (second_form, order 2), from one pass over the patch.
//
// S = sum_I B_I(l) c_I(l), B_I the cubic Bernstein polynomials; the corners are fixed, each
// tangent point c_T = X + omega(l_v) (Y - X) moves with one coordinate l_v, and the interior point
// is the blend c111 = sum over edges k of W_k I_k (docs/mathematics.md §3.2). With
// p = (1 - l_b) l_a, q = (1 - l_a) l_b and h = p + q, I_k = (p A1 + q B1) / h = A1 + tau (B1 - A1),
// tau = q / h: c111 = sum W_k A1_k + (W_k tau_k) (B1_k - A1_k), two scalar weights per edge whose
// chart partials are computed once and applied to the vectors. The product rule splits every
// partial into the polynomial's (the control net at l, as in de Casteljau) and the moving
// points' (their partials times B_I and its partials). Written out per term so that the
// compiler keeps everything in registers; the second-order part works on the control points'
// components along N (scalars), a third of the work of the full vectors.
//
// T is double (one point of one patch), or Lanes: two points of two patches at once in the two
// lanes of an SSE2 register, each lane computing exactly the numbers of the double version (the
// same IEEE operations in the same order).
using Bary = std::array<double, 3>;
using Lanes = double __attribute__((vector_size(16)));

// A 3-vector of T: Vec3 for double, two Vec3s side by side for Lanes.
struct Vec3x2 {
  Lanes x{}, y{}, z{};
};
inline Vec3x2 operator+(const Vec3x2& a, const Vec3x2& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3x2 operator-(const Vec3x2& a, const Vec3x2& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3x2 operator*(Lanes s, const Vec3x2& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3x2 operator*(double s, const Vec3x2& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3x2& operator+=(Vec3x2& a, const Vec3x2& b) noexcept { return a = a + b; }
inline Lanes dot(const Vec3x2& a, const Vec3x2& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3x2 pack(const Vec3& a, const Vec3& b) noexcept {
  return {Lanes{a.x, b.x}, Lanes{a.y, b.y}, Lanes{a.z, b.z}};
}
inline Vec3 lane(const Vec3x2& v, int i) noexcept { return {v.x[i], v.y[i], v.z[i]}; }

template <class T>
using Vec3Of = std::conditional_t<std::is_same_v<T, double>, Vec3, Vec3x2>;

// x where `keep` holds, else 0 (a lane mask for Lanes).
template <class M, class T>
T kept(M keep, T x) noexcept {
  return keep ? x : T{};
}

// The chart partials of the barycentrics: d l_m / du = eu[m], d l_m / dv = ev[m].
constexpr double eu[3] = {-1.0, 1.0, 0.0}, ev[3] = {-1.0, 0.0, 1.0};

template <class T>
struct Omega {
  T w, w1, w2;  // omega(s) and its first two derivatives
};
template <int order, class T>
Omega<T> omega_jet(T s) noexcept {
  const T r = 1 - s, inv = 1.0 / (r * r + s * s);
  Omega<T> o{s * s * inv, T{}, T{}};  // omega(s) = s^2 / ((1 - s)^2 + s^2)
  if constexpr (order >= 1) o.w1 = 2 * s * r * inv * inv;
  if constexpr (order >= 2) o.w2 = (2 - 4 * s) * inv * inv - 4 * s * r * (4 * s - 2) * inv * inv * inv;
  return o;
}

// One tangent point c = X + omega(l_v) (Y - X), next to corner x toward corner y, v the third
// corner (its Bernstein weight 3 l_x^2 l_y does not depend on l_v).
template <class T>
struct TangentTerm {
  Vec3Of<T> cp, diff;  // the point at l, Y - X
  T w1{}, w2{};        // omega' and omega'' at l_v
};

// One edge's share W (A1 + tau (B1 - A1)) of the interior point, with V = W tau: its weights
// and their chart partials (u, v), zero where the term is left out.
template <class T>
struct InteriorTerm {
  Vec3Of<T> delta;  // B1 - A1
  T W{}, V{}, tau{}, inv_h{}, P{};  // P = l_a l_b
  T Wd[2]{}, Vd[2]{}, taud[2]{}, hd[2]{}, Pd[2]{};
};

template <int order, class T>
class PatchJet {
 public:
  using V = Vec3Of<T>;
  using Rows = std::array<std::array<V, 3>, 3>;
  V S, du, dv;

  // `corner`: the patch's corner points, where they are (the mesh's positions: not copied).
  PatchJet(const std::array<const V*, 3>& corner, const Rows& A, const Rows& B, const std::array<T, 3>& l) noexcept
      : corner_(corner), A_(A), l_(l) {
    const T a = l[0], b = l[1], c = l[2];
    // Edge k = (a, b) opposite c: t_ac = A[k][0] -> B[k][0] with omega(l_b), t_bc = B[k][2] -> A[k][2]
    // with omega(l_a) (slot names cIJK: exponents of l0, l1, l2).
    const Omega<T> o0 = omega_jet<order>(a), o1 = omega_jet<order>(b), o2 = omega_jet<order>(c);
    tangent<0, 0, 2, 1>(o1, A[0][0], B[0][0]);  // edge 0: t_02 = c201
    tangent<1, 1, 2, 0>(o0, B[0][2], A[0][2]);  //         t_12 = c021
    tangent<2, 1, 0, 2>(o2, A[1][0], B[1][0]);  // edge 1: t_10 = c120
    tangent<3, 2, 0, 1>(o1, B[1][2], A[1][2]);  //         t_20 = c102
    tangent<4, 2, 1, 0>(o0, A[2][0], B[2][0]);  // edge 2: t_21 = c012
    tangent<5, 0, 1, 2>(o2, B[2][2], A[2][2]);  //         t_01 = c210
    const V &c201 = t_[0].cp, &c021 = t_[1].cp, &c120 = t_[2].cp, &c102 = t_[3].cp, &c012 = t_[4].cp,
            &c210 = t_[5].cp;
    // The interior point. W_k = l_a l_b / sigma is 0/0 only at the corners and 1/h is singular only
    // at corner c, where W = 0: there the term (weighted by 6 l0 l1 l2, which vanishes with its
    // first partials) is left out.
    sigma_ = a * b + b * c + c * a;
    s_ = 1.0 / sigma_;
    if constexpr (order >= 1) {
      const T s2 = s_ * s_;
      sd_[0] = -(a - b) * s2;  // sigma_u = l0 - l1, sigma_v = l0 - l2
      sd_[1] = -(a - c) * s2;
    }
    interior<0, 0, 1>(A[0][1], B[0][1]);
    interior<1, 1, 2>(A[1][1], B[1][1]);
    interior<2, 2, 0>(A[2][1], B[2][1]);
    const V &c300 = *corner[0], &c030 = *corner[1], &c003 = *corner[2];
    const T aa = a * a, bb = b * b, cc = c * c, ab = a * b, bc = b * c, ac = a * c;
    B111_ = 6.0 * ab * c;
    S = (aa * a) * c300 + (bb * b) * c030 + (cc * c) * c003 +
        3.0 * ((aa * b) * c210 + (ab * b) * c120 + (bb * c) * c021 + (b * cc) * c012 + (a * cc) * c102 +
               (aa * c) * c201) +
        B111_ * c111_;
    if constexpr (order >= 1) {
      // The polynomial's partials in the barycentrics (control net at l), then the chart's.
      const V d0 = 3.0 * (aa * c300 + bb * c120 + cc * c102 + (2 * ab) * c210 + (2 * ac) * c201 + (2 * bc) * c111_);
      const V d1 = 3.0 * (aa * c210 + bb * c030 + cc * c012 + (2 * ab) * c120 + (2 * ac) * c111_ + (2 * bc) * c021);
      const V d2 = 3.0 * (aa * c201 + bb * c021 + cc * c003 + (2 * ab) * c111_ + (2 * ac) * c102 + (2 * bc) * c012);
      du = (d1 - d0) + moving_u_ + B111_ * c111d_[0];
      dv = (d2 - d0) + moving_v_ + B111_ * c111d_[1];
    }
  }

  // N . S_uu, N . S_uv, N . S_vv for the unit normal N (order 2).
  std::array<T, 3> second_form(const V& N) const noexcept {
    static_assert(order >= 2);
    const T a = l_[0], b = l_[1], c = l_[2];
    T uu{}, uv{}, vv{};
    // The moving tangent points: (B_T)_D (c_T)_E + (B_T)_E (c_T)_D + B_T (c_T)_DE along N.
    moving_second<0, 0, 2, 1>(N, uu, uv, vv);
    moving_second<1, 1, 2, 0>(N, uu, uv, vv);
    moving_second<2, 1, 0, 2>(N, uu, uv, vv);
    moving_second<3, 2, 0, 1>(N, uu, uv, vv);
    moving_second<4, 2, 1, 0>(N, uu, uv, vv);
    moving_second<5, 0, 1, 2>(N, uu, uv, vv);
    // The interior point's partials along N, then 2 sym((B111)_D (c111)_E) + B111 (c111)_DE.
    T n111{}, n111d[2]{}, n111dd[3]{};
    // sigma's second chart partials are constant: -2, -1, -2; s = 1 / sigma.
    const T s2 = s_ * s_, s3 = s2 * s_, sg[2] = {a - b, a - c};
    const T sdd[3] = {2.0 * s2 + 2.0 * sg[0] * sg[0] * s3, s2 + 2.0 * sg[0] * sg[1] * s3,
                      2.0 * s2 + 2.0 * sg[1] * sg[1] * s3};
    interior_second<0, 0, 1>(N, sdd, n111, n111d, n111dd);
    interior_second<1, 1, 2>(N, sdd, n111, n111d, n111dd);
    interior_second<2, 2, 0>(N, sdd, n111, n111d, n111dd);
    const T Bd[2] = {6.0 * c * (a - b), 6.0 * b * (a - c)};  // (B111)_u, (B111)_v
    uu += 2.0 * Bd[0] * n111d[0] + B111_ * n111dd[0];
    uv += Bd[0] * n111d[1] + Bd[1] * n111d[0] + B111_ * n111dd[1];
    vv += 2.0 * Bd[1] * n111d[1] + B111_ * n111dd[2];
    // The polynomial (control net at l) along N: its barycentric second partials, then the chart's.
    const T n300 = dot(*corner_[0], N), n030 = dot(*corner_[1], N), n003 = dot(*corner_[2], N);
    const T n201 = dot(t_[0].cp, N), n021 = dot(t_[1].cp, N), n120 = dot(t_[2].cp, N), n102 = dot(t_[3].cp, N),
            n012 = dot(t_[4].cp, N), n210 = dot(t_[5].cp, N);
    const T d00 = a * n300 + b * n210 + c * n201, d11 = a * n120 + b * n030 + c * n021,
            d22 = a * n102 + b * n012 + c * n003, d01 = a * n210 + b * n120 + c * n111,
            d02 = a * n201 + b * n111 + c * n102, d12 = a * n111 + b * n021 + c * n012;
    uu += 6.0 * (d11 - 2.0 * d01 + d00);
    uv += 6.0 * (d12 - d01 - d02 + d00);
    vv += 6.0 * (d22 - 2.0 * d02 + d00);
    return {uu, uv, vv};
  }

 private:
  template <int i, int x, int y, int v>
  void tangent(const Omega<T>& o, const V& X, const V& Y) noexcept {
    TangentTerm<T>& t = t_[i];
    t.diff = Y - X;
    t.cp = X + o.w * t.diff;
    if constexpr (order >= 1) {
      if constexpr (order >= 2) t.w1 = o.w1, t.w2 = o.w2;
      // S_D += B_T omega' (d l_v / dD) (Y - X), B_T = 3 l_x^2 l_y.
      const V d1 = (3 * l_[x] * l_[x] * l_[y] * o.w1) * t.diff;
      if constexpr (eu[v] != 0.0) moving_u_ += eu[v] * d1;
      if constexpr (ev[v] != 0.0) moving_v_ += ev[v] * d1;
    }
  }

  template <int i, int x, int y, int v>
  void moving_second(const V& N, T& uu, T& uv, T& vv) const noexcept {
    const TangentTerm<T>& t = t_[i];
    const T d = dot(t.diff, N);
    const T lx = l_[x], ly = l_[y];
    const T B = 3 * lx * lx * ly;
    const T Bu = 3 * (2 * lx * ly * eu[x] + lx * lx * eu[y]), Bv = 3 * (2 * lx * ly * ev[x] + lx * lx * ev[y]);
    const T g1 = t.w1 * d, g2 = B * t.w2 * d;  // (c_T)_D = omega' e_D[v] d, (c_T)_DE = omega'' e_D[v] e_E[v] d
    uu += 2 * Bu * eu[v] * g1 + eu[v] * eu[v] * g2;
    uv += (Bu * ev[v] + Bv * eu[v]) * g1 + eu[v] * ev[v] * g2;
    vv += 2 * Bv * ev[v] * g1 + ev[v] * ev[v] * g2;
  }

  template <int k, int ia, int ib>
  void interior(const V& A1, const V& B1) noexcept {
    InteriorTerm<T>& t = in_[k];
    const T la = l_[ia], lb = l_[ib];
    const T h = la + lb - 2 * la * lb;
    const auto on = (sigma_ > 1e-300 || sigma_ < -1e-300) && (h > 1e-300 || h < -1e-300);
    const T inv_h = kept(on, 1.0 / h), P = la * lb, W = kept(on, P * s_), tau = (1 - la) * lb * inv_h, V_ = W * tau;
    const V delta = B1 - A1;
    c111_ += W * A1 + V_ * delta;
    if constexpr (order >= 1) {
      T Pd[2], Wd[2], hd[2], taud[2], Vd[2];
      derivatives<ia, ib, 0>(on, la, lb, P, W, tau, inv_h, Pd, Wd, hd, taud, Vd);
      derivatives<ia, ib, 1>(on, la, lb, P, W, tau, inv_h, Pd, Wd, hd, taud, Vd);
      c111d_[0] += Wd[0] * A1 + Vd[0] * delta;
      c111d_[1] += Wd[1] * A1 + Vd[1] * delta;
      if constexpr (order >= 2) {
        t.inv_h = inv_h, t.P = P, t.W = W, t.tau = tau, t.V = V_, t.delta = delta;
        for (int D = 0; D < 2; ++D)
          t.Pd[D] = Pd[D], t.Wd[D] = Wd[D], t.hd[D] = hd[D], t.taud[D] = taud[D], t.Vd[D] = Vd[D];
        on_[k] = on;
      }
    }
  }

  // The chart partial along D (0: u, 1: v) of an interior term's weights.
  template <int ia, int ib, int D, class M>
  void derivatives(M on, T la, T lb, T P, T W, T tau, T inv_h, T Pd[2], T Wd[2], T hd[2], T taud[2],
                   T Vd[2]) const noexcept {
    constexpr double ea = D == 0 ? eu[ia] : ev[ia], eb = D == 0 ? eu[ib] : ev[ib];
    Pd[D] = ea * lb + la * eb;
    Wd[D] = kept(on, Pd[D] * s_ + P * sd_[D]);
    const T qd = -ea * lb + (1 - la) * eb;
    hd[D] = ea * (1 - 2 * lb) + eb * (1 - 2 * la);
    taud[D] = (qd - tau * hd[D]) * inv_h;
    Vd[D] = Wd[D] * tau + W * taud[D];
  }

  // Edge k's share of the interior point along N, with its chart partials (order 2). `sdd`: the
  // second chart partials of s = 1 / sigma (uu, uv, vv).
  template <int k, int ia, int ib>
  void interior_second(const V& N, const T sdd[3], T& n, T nd[2], T ndd[3]) const noexcept {
    const InteriorTerm<T>& t = in_[k];
    const T alpha = dot(A_[k][1], N), delta = dot(t.delta, N);
    n += t.W * alpha + t.V * delta;
    for (int D = 0; D < 2; ++D) nd[D] += t.Wd[D] * alpha + t.Vd[D] * delta;
    ndd[0] += second_weight<ia, ib, 0, 0>(k, t, sdd[0], alpha, delta);
    ndd[1] += second_weight<ia, ib, 0, 1>(k, t, sdd[1], alpha, delta);
    ndd[2] += second_weight<ia, ib, 1, 1>(k, t, sdd[2], alpha, delta);
  }

  // The second chart partial along D, E of an interior term's share along N (its weights' partials
  // applied to alpha = N . A1 and delta = N . (B1 - A1)); `sdd` is that partial of s = 1 / sigma.
  template <int ia, int ib, int D, int E>
  T second_weight(int k, const InteriorTerm<T>& t, T sdd, T alpha, T delta) const noexcept {
    constexpr double eDa = D == 0 ? eu[ia] : ev[ia], eDb = D == 0 ? eu[ib] : ev[ib];
    constexpr double eEa = E == 0 ? eu[ia] : ev[ia], eEb = E == 0 ? eu[ib] : ev[ib];
    constexpr double Pdd = eDa * eEb + eEa * eDb;  // P = l_a l_b; q_DE = -Pdd, h_DE = -2 Pdd
    const T Wdd = kept(on_[k], Pdd * s_ + t.Pd[D] * sd_[E] + t.Pd[E] * sd_[D] + t.P * sdd);
    const T taudd = ((2 * t.tau - 1) * Pdd - t.taud[D] * t.hd[E] - t.taud[E] * t.hd[D]) * t.inv_h;
    const T Vdd = Wdd * t.tau + t.Wd[D] * t.taud[E] + t.Wd[E] * t.taud[D] + t.W * taudd;
    return Wdd * alpha + Vdd * delta;
  }

  using Mask = decltype(T{} > 0.0 || T{} < 0.0);
  const std::array<const V*, 3> corner_;
  const Rows& A_;
  const std::array<T, 3> l_;
  TangentTerm<T> t_[6];
  InteriorTerm<T> in_[3];
  Mask on_[3]{};
  V c111_{}, c111d_[2]{}, moving_u_{}, moving_v_{};
  T sigma_{}, s_{}, sd_[2]{}, B111_{};
};

}  // namespace

namespace {

// The corner l is exactly at (l_c = 1, the others 0), or -1.
int exact_corner(const Bary& l) {
  for (int c = 0; c < 3; ++c)
    if (l[c] == 1.0 && l[(c + 1) % 3] == 0.0 && l[(c + 2) % 3] == 0.0) return c;
  return -1;
}

}  // namespace

inline Vec3 Png1Surface::unit_normal(Face f, const std::array<double, 3>& l, const Vec3& du, const Vec3& dv,
                                     const Vec3& n) const noexcept {
  const double len = norm(n), scale = norm2(du) + norm2(dv);
  if (len > 1e-14 * scale && std::isfinite(len) && std::isfinite(scale)) return orientation(f) * (n / len);
  return degenerate_normal(f, l, du, dv);
}

SurfaceSample Png1Surface::eval(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  SurfaceSample out;
  if (const int c = exact_corner(bary); c >= 0) {
    const std::array<Vec3, 3> corner = corner_points(f);
    // At a corner (enter_fan's and a path's start at a vertex) the patch is its corner with
    // barycentric partials 3 x the control points next to it, the tangent points at omega(0) = 0
    // (PatchJet's numbers there, without the blends).
    const Vec3 next[3][3] = {{corner[0], p.b[2][2], p.a[0][0]},
                             {p.a[1][0], corner[1], p.b[0][2]},
                             {p.b[1][2], p.a[2][0], corner[2]}};
    out.position = corner[c];
    out.du = 3.0 * next[c][1] - 3.0 * next[c][0];
    out.dv = 3.0 * next[c][2] - 3.0 * next[c][0];
  } else {
    const PatchJet<1, double> j(corner_addresses(f), p.a, p.b, bary);
    out.position = j.S;
    out.du = j.du;
    out.dv = j.dv;
  }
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

Vec3 Png1Surface::degenerate_normal(Face f, const std::array<double, 3>& l, const Vec3& du, const Vec3& dv) const noexcept {
  const Patch& p = patches_[f.idx()];
  const std::array<Vec3, 3> corner = corner_points(f);
  const double sign = orientation(f);
  // Rescaled (tangent vectors too large or too small to square), then inside the face.
  Vec3 m = plane_normal(du, dv);
  for (const double k : {1e-7, 1e-5, 1e-3}) {
    if (norm2(m) > 0.0) return sign * m;
    const std::array<double, 3> in{(1 - k) * l[0] + k / 3, (1 - k) * l[1] + k / 3, (1 - k) * l[2] + k / 3};
    const PatchJet<1, double> j(corner_addresses(f), p.a, p.b, in);
    m = plane_normal(j.du, j.dv);
  }
  if (norm2(m) > 0.0) return sign * m;
  const Vec3 flat = plane_normal(corner[1] - corner[0], corner[2] - corner[0]);
  return norm2(flat) > 0.0 ? sign * flat : Vec3{0.0, 0.0, 1.0};
}

Vec3 Png1Surface::position(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  return PatchJet<0, double>(corner_addresses(f), p.a, p.b, bary).S;
}

namespace {

// ShapeSample::chart_u, chart_v from the Gram matrix g of (du, dv): the rows of G^-1 [du dv]^T.
void set_chart_basis(Png1Surface::ShapeSample& out, const Gram2& g) {
  const SurfaceSample& s = out.sample;
  if (!g.invertible()) {
    out.chart_u = out.chart_v = Vec3{};
    return;
  }
  out.chart_u = (g.g22 * s.du - g.g12 * s.dv) / g.det;
  out.chart_v = (g.g11 * s.dv - g.g12 * s.du) / g.det;
}

// A point's shape sample from its sample (position, S_u, S_v, normal), |S_u x S_v| and the second
// fundamental form II = N . S_ij (L, M, Nn): dN from Weingarten's equations,
// [N_u N_v] = -[S_u S_v] G^-1 II; zero where the chart is degenerate.
void weingarten(Png1Surface::ShapeSample& out, double len, double L, double M, double Nn) {
  const SurfaceSample& s = out.sample;
  const Gram2 g(s.du, s.dv);
  set_chart_basis(out, g);
  // G^-1 II column by column are the chart coordinates of -N_u and -N_v.
  out.normal_u = -(L * out.chart_u + M * out.chart_v);
  out.normal_v = -(M * out.chart_u + Nn * out.chart_v);
  if (!(len > 1e-14 * (g.g11 + g.g22)) || !g.invertible() || !is_finite(out.normal_u) || !is_finite(out.normal_v))
    out.normal_u = out.normal_v = Vec3{};
}

// At a corner the interior point's limit depends on the direction of approach (the patch is
// only C1 there): no second derivatives (shape_by_differences).
bool at_corner(const Bary& l) { return !(std::abs(l[0] * l[1] + l[1] * l[2] + l[2] * l[0]) > 1e-300); }

}  // namespace

Png1Surface::ShapeSample Png1Surface::shape(Face f, const std::array<double, 3>& bary) const noexcept {
  const Patch& p = patches_[f.idx()];
  const Bary l = bary;
  if (at_corner(l)) return shape_by_differences(f, bary);
  // The sample, then II from the second partials' normal components.
  const PatchJet<2, double> j(corner_addresses(f), p.a, p.b, l);
  ShapeSample out;
  SurfaceSample& s = out.sample;
  s.position = j.S;
  s.du = j.du;
  s.dv = j.dv;
  const Vec3 n = cross(s.du, s.dv);
  const double len = norm(n);
  s.normal = unit_normal(f, l, s.du, s.dv, n);
  const auto [L, M, Nn] = j.second_form(s.normal);
  weingarten(out, len, L, M, Nn);
  return out;
}

void Png1Surface::shape_pair(Face f, const std::array<double, 3>& l, Face g, const std::array<double, 3>& m,
                             ShapeSample& at_f, ShapeSample& at_g) const noexcept {
  if (at_corner(l) || at_corner(m)) {
    at_f = shape(f, l);
    at_g = shape(g, m);
    return;
  }
  // Lane 0 is (f, l), lane 1 (g, m).
  const Patch &p = patches_[f.idx()], &q = patches_[g.idx()];
  using Jet2 = PatchJet<2, Lanes>;
  const std::array<Vec3, 3> pc = corner_points(f), qc = corner_points(g);
  std::array<Vec3x2, 3> corner;
  Jet2::Rows a, b;
  for (int i = 0; i < 3; ++i) {
    corner[i] = pack(pc[i], qc[i]);
    for (int k = 0; k < 3; ++k) a[i][k] = pack(p.a[i][k], q.a[i][k]), b[i][k] = pack(p.b[i][k], q.b[i][k]);
  }
  const Jet2 j({&corner[0], &corner[1], &corner[2]}, a, b, {Lanes{l[0], m[0]}, Lanes{l[1], m[1]}, Lanes{l[2], m[2]}});
  ShapeSample* out[2] = {&at_f, &at_g};
  const Face face[2] = {f, g};
  const Bary bary[2] = {l, m};
  double len[2];
  for (int i = 0; i < 2; ++i) {
    SurfaceSample& s = out[i]->sample;
    s.position = lane(j.S, i);
    s.du = lane(j.du, i);
    s.dv = lane(j.dv, i);
    const Vec3 n = cross(s.du, s.dv);
    len[i] = norm(n);
    s.normal = unit_normal(face[i], bary[i], s.du, s.dv, n);
  }
  const auto [L, M, Nn] = j.second_form(pack(at_f.sample.normal, at_g.sample.normal));
  for (int i = 0; i < 2; ++i) weingarten(*out[i], len[i], L[i], M[i], Nn[i]);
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
  set_chart_basis(out, Gram2(out.sample.du, out.sample.dv));
  out.normal_u = (chart[1][1] * derivative[0] - chart[0][1] * derivative[1]) / det;
  out.normal_v = (chart[0][0] * derivative[1] - chart[1][0] * derivative[0]) / det;
  return out;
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
