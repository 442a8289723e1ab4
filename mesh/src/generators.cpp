#include "geotrace/mesh/generators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

namespace geotrace {

namespace {

constexpr double pi = std::numbers::pi;

// Grid helper: vertex (i, j) of an ni x nj grid, row-major.
struct Grid {
  int ni, nj;
  std::uint32_t at(int i, int j) const { return std::uint32_t(i * nj + j); }
};

void add_quad(TriangleSoup& s, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  const std::uint32_t q[4] = {a, b, c, d};
  s.add_polygon(q, {}, 0);
}

// Fills the file normals from one normal per vertex.
void set_vertex_normals(TriangleSoup& s, const std::vector<Vec3>& vertex_normals) {
  s.corner_normals.clear();
  for (const auto& t : s.triangles)
    for (std::uint32_t v : t) s.corner_normals.push_back(vertex_normals[v]);
}

}  // namespace

TriangleSoup make_icosphere(int level) {
  TriangleSoup s;
  s.source = "icosphere(" + std::to_string(level) + ")";
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const Vec3 base[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const Vec3& p : base) s.positions.push_back(normalize(p));
  std::vector<std::array<std::uint32_t, 3>> faces = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto [it, inserted] = midpoint.try_emplace(key, std::uint32_t(s.positions.size()));
      if (inserted) s.positions.push_back(normalize(s.positions[a] + s.positions[b]));
      return it->second;
    };
    std::vector<std::array<std::uint32_t, 3>> finer;
    for (const auto& f : faces) {
      const std::uint32_t a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
      finer.push_back({f[0], a, c});
      finer.push_back({f[1], b, a});
      finer.push_back({f[2], c, b});
      finer.push_back({a, b, c});
    }
    faces = std::move(finer);
  }
  for (const auto& f : faces) s.add_polygon(f, {}, 0);
  set_vertex_normals(s, s.positions);
  return s;
}

TriangleSoup make_torus(int nu, int nv, double R, double r) {
  TriangleSoup s;
  s.source = "torus(" + std::to_string(nu) + "x" + std::to_string(nv) + ")";
  const Grid g{nu, nv};
  std::vector<Vec3> normals;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * j / nv;
      s.positions.push_back({(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
      normals.push_back({std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)});
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      add_quad(s, g.at(i, j), g.at((i + 1) % nu, j), g.at((i + 1) % nu, (j + 1) % nv), g.at(i, (j + 1) % nv));
  set_vertex_normals(s, normals);
  return s;
}

TriangleSoup make_ellipsoid(int nu, int nv, double a, double b, double c) {
  TriangleSoup s;
  s.source = "ellipsoid(" + std::to_string(nu) + "x" + std::to_string(nv) + ")";
  std::vector<Vec3> normals;
  auto add = [&](const Vec3& p) {
    s.positions.push_back(p);
    normals.push_back(normalize({p.x / (a * a), p.y / (b * b), p.z / (c * c)}));
  };
  add({0, 0, c});  // north pole 0
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = 2 * pi * i / nu, v = pi * j / nv;
      add({a * std::cos(u) * std::sin(v), b * std::sin(u) * std::sin(v), c * std::cos(v)});
    }
  add({0, 0, -c});  // south pole
  const auto south = std::uint32_t(s.positions.size() - 1);
  auto ring = [nu](int j, int i) { return std::uint32_t(1 + (j - 1) * nu + (i % nu)); };
  for (int i = 0; i < nu; ++i) {
    const std::uint32_t top[3] = {0, ring(1, i), ring(1, i + 1)};
    s.add_polygon(top, {}, 0);
    for (int j = 1; j + 1 < nv; ++j) add_quad(s, ring(j, i), ring(j + 1, i), ring(j + 1, i + 1), ring(j, i + 1));
    const std::uint32_t bottom[3] = {south, ring(nv - 1, i + 1), ring(nv - 1, i)};
    s.add_polygon(bottom, {}, 0);
  }
  set_vertex_normals(s, normals);
  return s;
}

TriangleSoup make_hyperboloid(int nu, int nv, double a, double c) {
  TriangleSoup s;
  s.source = "hyperboloid(" + std::to_string(nu) + "x" + std::to_string(nv) + ")";
  const Grid g{nu + 1, nv};
  std::vector<Vec3> normals;
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = -1.0 + 2.0 * i / nu, v = 2 * pi * j / nv, rho = a * std::sqrt(1 + u * u);
      const Vec3 p{rho * std::cos(v), rho * std::sin(v), c * u};
      s.positions.push_back(p);
      normals.push_back(normalize({p.x / (a * a), p.y / (a * a), -p.z / (c * c)}));
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) add_quad(s, g.at(i, j), g.at(i, (j + 1) % nv), g.at(i + 1, (j + 1) % nv), g.at(i + 1, j));
  set_vertex_normals(s, normals);
  return s;
}

TriangleSoup make_disc(int rings, int sectors) {
  TriangleSoup s;
  s.source = "disc(" + std::to_string(rings) + "x" + std::to_string(sectors) + ")";
  s.positions.push_back({0, 0, 0});
  for (int r = 1; r <= rings; ++r)
    for (int k = 0; k < sectors; ++k) {
      const double a = 2 * pi * k / sectors, rad = double(r) / rings;
      s.positions.push_back({rad * std::cos(a), rad * std::sin(a), 0});
    }
  auto at = [sectors](int r, int k) { return r == 0 ? 0u : std::uint32_t(1 + (r - 1) * sectors + (k % sectors)); };
  for (int k = 0; k < sectors; ++k) {
    const std::uint32_t t[3] = {0, at(1, k), at(1, k + 1)};
    s.add_polygon(t, {}, 0);
    for (int r = 1; r < rings; ++r) add_quad(s, at(r, k), at(r + 1, k), at(r + 1, k + 1), at(r, k + 1));
  }
  set_vertex_normals(s, std::vector<Vec3>(s.positions.size(), Vec3{0, 0, 1}));
  return s;
}

TriangleSoup make_moebius(int n, double w, int rows) {
  TriangleSoup s;
  s.source = "moebius(" + std::to_string(n) + ")";
  for (int i = 0; i < n; ++i) {
    const double u = 2 * pi * i / n;
    const Vec3 centre{std::cos(u), std::sin(u), 0};
    const Vec3 across{std::cos(u / 2) * std::cos(u), std::cos(u / 2) * std::sin(u), std::sin(u / 2)};
    for (int j = 0; j <= rows; ++j) s.positions.push_back(centre + (-w + 2.0 * w * j / rows) * across);
  }
  // After a full turn the strip's sides have swapped: column n is column 0 upside down.
  const auto id = [&](int i, int j) { return std::uint32_t(i < n ? i * (rows + 1) + j : rows - j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < rows; ++j) add_quad(s, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  return s;
}

TriangleSoup make_klein_bottle(int nu, int nv) {
  TriangleSoup s;
  s.source = "klein_bottle(" + std::to_string(nu) + "x" + std::to_string(nv) + ")";
  const Grid g{nu, nv};
  const double R = 3.0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * (j + 0.5) / nv;  // half-offset: no vertex on v = 0
      const double r = R + std::cos(u / 2) * std::sin(v) - std::sin(u / 2) * std::sin(2 * v);
      s.positions.push_back({r * std::cos(u), r * std::sin(u), std::sin(u / 2) * std::sin(v) + std::cos(u / 2) * std::sin(2 * v)});
    }
  // Column nu is column 0 with v reflected: v_j = 2 pi (j + 1/2) / nv maps to -v_j = v_(nv-1-j).
  auto at = [&](int i, int j) { return i < nu ? g.at(i, j % nv) : g.at(0, nv - 1 - (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) add_quad(s, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  return s;
}

TriangleSoup make_rp2() {
  TriangleSoup ico = make_icosphere(0);
  TriangleSoup s;
  s.source = "rp2";
  // Antipodal icosahedron vertices come in pairs; keep one of each and glue antipodal faces.
  std::vector<std::uint32_t> rep(12);
  for (std::uint32_t v = 0; v < 12; ++v) {
    rep[v] = v;
    for (std::uint32_t w = 0; w < v; ++w)
      if (norm(ico.positions[v] + ico.positions[w]) < 1e-9) rep[v] = rep[w];
  }
  std::map<std::uint32_t, std::uint32_t> index;
  for (std::uint32_t v = 0; v < 12; ++v)
    if (rep[v] == v) {
      index[v] = std::uint32_t(s.positions.size());
      s.positions.push_back(ico.positions[v]);
    }
  std::set<std::array<std::uint32_t, 3>> seen;
  for (const auto& f : ico.triangles) {
    std::array<std::uint32_t, 3> t = {index[rep[f[0]]], index[rep[f[1]]], index[rep[f[2]]]};
    auto key = t;
    std::sort(key.begin(), key.end());
    if (seen.insert(key).second) s.add_polygon(t, {}, 0);
  }
  return s;
}

}  // namespace geotrace
