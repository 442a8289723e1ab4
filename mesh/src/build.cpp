#include "geotrace/mesh/build.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <utility>
#include <string>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/format.h"
#include "huge_pages.h"

namespace geotrace {

namespace {

constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();

// Disjoint sets over face corners; the root of a set is its smallest member (deterministic).
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

// The edges of a triangle list: the one or two face sides (3 * face + corner, the side running
// from corner to corner + 1 in input order) of each undirected vertex pair.
struct EdgeSides {
  std::vector<std::uint32_t> first, second;  // second == none on a boundary edge
  std::vector<std::uint32_t> side_edge;      // per side
};

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// The two vertices of side s (from corner s % 3 to the next, in input order), smaller first.
std::pair<std::uint32_t, std::uint32_t> side_ends(const Triangles& tri, std::size_t s) {
  const std::uint32_t a = tri[s / 3][s % 3], b = tri[s / 3][(s + 1) % 3];
  return {std::min(a, b), std::max(a, b)};
}

// The sides grouped by their smaller vertex: those of vertex v are side[start[v]] to
// side[start[v + 1]] - 1, in increasing side order (a stable counting sort, linear in the sides:
// sorting 16-byte (key, side) pairs took 0.38 s of the 0.68 s build on a million faces).
struct SidesByVertex {
  std::vector<std::uint32_t> start, side;
};

SidesByVertex sides_by_smaller_vertex(const Triangles& tri, std::size_t vertex_count) {
  const std::size_t sides = 3 * tri.size();
  SidesByVertex by{std::vector<std::uint32_t>(vertex_count + 1, 0), detail::huge_vector<std::uint32_t>(sides)};
  for (std::size_t s = 0; s < sides; ++s) ++by.start[side_ends(tri, s).first + 1];
  std::partial_sum(by.start.begin(), by.start.end(), by.start.begin());
  std::vector<std::uint32_t> fill(by.start.begin(), by.start.end() - 1);
  for (std::size_t s = 0; s < sides; ++s) by.side[fill[side_ends(tri, s).first]++] = std::uint32_t(s);
  return by;
}

// Sorts one vertex's sides by their larger vertex, keeping side order among equal ones (an
// insertion sort: a vertex has a handful of sides); returns the number of distinct larger
// vertices (its edges), or none when more than two sides share one (a non-manifold edge).
std::uint32_t sort_vertex_sides(const Triangles& tri, std::span<std::uint32_t> sides) {
  for (std::size_t i = 1; i < sides.size(); ++i) {
    const std::uint32_t s = sides[i], key = side_ends(tri, s).second;
    std::size_t j = i;
    for (; j > 0 && side_ends(tri, sides[j - 1]).second > key; --j) sides[j] = sides[j - 1];
    sides[j] = s;
  }
  std::uint32_t edges = 0;
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i + 1;
    while (j < sides.size() && side_ends(tri, sides[j]).second == side_ends(tri, sides[i]).second) ++j;
    if (j - i > 2) return none;
    ++edges;
    i = j;
  }
  return edges;
}

[[noreturn]] void throw_nonmanifold_edge(const Triangles& tri, const std::vector<Vec3>& pos, std::span<const std::uint32_t> sides,
                                         const std::string& source) {
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i + 1;
    while (j < sides.size() && side_ends(tri, sides[j]) == side_ends(tri, sides[i])) ++j;
    if (j - i > 2) {
      const auto [a, b] = side_ends(tri, sides[i]);
      std::string faces;
      for (std::size_t k = i; k < j && k < i + 6; ++k) faces += (k > i ? ", " : "") + std::to_string(sides[k] / 3);
      if (j - i > 6) faces += ", ...";
      throw TopologyError(source + ": non-manifold edge between " + format_vertex(a, pos[a]) + " and " +
                          format_vertex(b, pos[b]) + ": shared by " + std::to_string(j - i) + " faces (" + faces + ")");
    }
    i = j;
  }
  throw std::logic_error("throw_nonmanifold_edge: no edge has more than two sides");
}

// The edges in (smaller vertex, larger vertex) order, each with its sides in increasing order.
EdgeSides pair_sides(const Triangles& tri, const std::vector<Vec3>& pos, const std::string& source) {
  const std::size_t nv = pos.size();
  SidesByVertex by = sides_by_smaller_vertex(tri, nv);
  auto sides_of = [&by](std::size_t v) {
    return std::span<std::uint32_t>(by.side.data() + by.start[v], by.side.data() + by.start[v + 1]);
  };
  std::vector<std::uint32_t> first_edge(nv + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) first_edge[v + 1] = sort_vertex_sides(tri, sides_of(v));
  });
  for (std::size_t v = 0; v < nv; ++v)
    if (first_edge[v + 1] == none) throw_nonmanifold_edge(tri, pos, sides_of(v), source);
  std::partial_sum(first_edge.begin(), first_edge.end(), first_edge.begin());
  const std::size_t ne = first_edge[nv];
  EdgeSides edges{detail::huge_vector<std::uint32_t>(ne), detail::huge_vector<std::uint32_t>(ne),
                  detail::huge_vector<std::uint32_t>(3 * tri.size())};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      const std::span<const std::uint32_t> sides = sides_of(v);
      std::uint32_t e = first_edge[v];
      for (std::size_t i = 0; i < sides.size(); ++e) {
        const bool pair = i + 1 < sides.size() && side_ends(tri, sides[i + 1]) == side_ends(tri, sides[i]);
        edges.first[e] = sides[i];
        edges.second[e] = pair ? sides[i + 1] : none;
        edges.side_edge[sides[i]] = e;
        if (pair) edges.side_edge[sides[i + 1]] = e;
        i += pair ? 2 : 1;
      }
    }
  });
  return edges;
}


// The side across edge-sharing side s, or none on the boundary.
std::uint32_t other_side(const EdgeSides& edges, std::uint32_t s) {
  const std::uint32_t e = edges.side_edge[s];
  return edges.first[e] == s ? edges.second[e] : edges.first[e];
}

// Vertex fans: corners of one vertex are in the same fan when their faces share an edge at
// that vertex. More than one fan at a vertex makes it non-manifold.
DisjointSets corner_fans(const Triangles& tri, const EdgeSides& edges) {
  DisjointSets fans(3 * tri.size());
  for (std::size_t e = 0; e < edges.first.size(); ++e) {
    if (edges.second[e] == none) continue;
    const std::uint32_t s0 = edges.first[e], s1 = edges.second[e];
    const std::uint32_t f = s0 / 3, g = s1 / 3;
    for (std::uint32_t v : {tri[f][s0 % 3], tri[f][(s0 + 1) % 3]})
      fans.unite(3 * f + corner_of(tri[f], v, f), 3 * g + corner_of(tri[g], v, g));
  }
  return fans;
}

// The number of corners of vertex v's fan through corner c (v = tri[c / 3][c % 3]), walking
// across the edge-sharing sides at v both ways from c; stops early (returning more than `limit`)
// if the walk does not close up within `limit` corners, as on malformed input.
std::size_t fan_size(const Triangles& tri, const EdgeSides& edges, std::uint32_t c, std::size_t limit) {
  const std::uint32_t v = tri[c / 3][c % 3];
  std::size_t count = 1;
  // The two sides of a face at its corner i: i (from v onward) and i + 2 (into v).
  for (const std::uint32_t first_side : {3 * (c / 3) + (c + 2) % 3, c}) {
    std::uint32_t s = first_side;
    for (;;) {
      const std::uint32_t t = other_side(edges, s);
      if (t == none) break;  // the boundary: the walk goes the other way from c
      const std::uint32_t g = t / 3, j = std::uint32_t(corner_of(tri[g], v, g));
      if (3 * g + j == c) return count;  // around a closed fan
      if (++count > limit) return count;
      s = 3 * g + (t % 3 == j ? (j + 2) % 3 : j);
    }
  }
  return count;
}

// True when the corners of every vertex form a single fan (the manifold case, where split_fans
// changes nothing): one walk per vertex, in parallel, against its corner count.
bool every_vertex_has_one_fan(const Triangles& tri, const EdgeSides& edges, std::size_t vertex_count) {
  std::vector<std::uint32_t> corners(vertex_count, 0), some_corner(vertex_count, none);
  for (std::uint32_t c = 0; c < 3 * tri.size(); ++c) {
    const std::uint32_t v = tri[c / 3][c % 3];
    ++corners[v];
    if (some_corner[v] == none) some_corner[v] = c;
  }
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, vertex_count), true,
      [&](const tbb::blocked_range<std::size_t>& r, bool ok) {
        for (std::size_t v = r.begin(); ok && v != r.end(); ++v)
          ok = some_corner[v] == none || fan_size(tri, edges, some_corner[v], corners[v]) == corners[v];
        return ok;
      },
      [](bool a, bool b) { return a && b; });
}

// Gives every fan of a vertex after its first a copy of the vertex (split_nonmanifold_vertices),
// or rejects the mesh at the first vertex with two fans. Renumbers `tri`, appends to `pos`.
void split_fans(const TriangleSoup& soup, const BuildOptions& options, const EdgeSides& edges, Triangles& tri,
                std::vector<Vec3>& pos, BuildReport& report) {
  if (every_vertex_has_one_fan(tri, edges, pos.size())) return;
  const std::size_t nf = tri.size();
  DisjointSets fans = corner_fans(tri, edges);
  std::vector<std::uint32_t> fan_vertex(3 * nf, none);  // per root corner: the vertex id its fan gets
  std::vector<std::uint8_t> has_fan(pos.size(), 0);
  for (std::uint32_t c = 0; c < 3 * nf; ++c) {
    const std::uint32_t v = tri[c / 3][c % 3], root = fans.find(c);
    if (fan_vertex[root] != none) {
      tri[c / 3][c % 3] = fan_vertex[root];
      continue;
    }
    if (!has_fan[v]) {
      has_fan[v] = 1;
      fan_vertex[root] = v;
      continue;
    }
    if (!options.split_nonmanifold_vertices) {
      std::vector<std::uint32_t> roots;
      for (std::uint32_t k = 0; k < 3 * nf; ++k)
        if (soup.triangles[k / 3][k % 3] == v) roots.push_back(fans.find(k));
      std::sort(roots.begin(), roots.end());
      const auto count = std::unique(roots.begin(), roots.end()) - roots.begin();
        throw TopologyError(soup.source + ": non-manifold " + format_vertex(v, pos[v]) + ": its faces form " +
                            std::to_string(count) + " separate fans " + std::string(kSplitRemedy));
    }
    fan_vertex[root] = std::uint32_t(pos.size());
    report.source_vertex.push_back(report.source_vertex[v]);
    pos.push_back(pos[v]);
    tri[c / 3][c % 3] = fan_vertex[root];
    ++report.vertices_split;
  }
}

// Per face: flipped against the walk's orientation, its component; per component: orientable.
struct Orientation {
  std::vector<std::uint8_t> flip;
  std::vector<std::uint32_t> component;
  std::vector<std::uint8_t> orientable;
};

// Orients the component of face `seed` breadth-first (queue: scratch), the smaller set of faces
// flipped; returns how many are.
std::size_t orient_component(const Triangles& tri, const EdgeSides& edges, std::uint32_t seed,
                             std::vector<std::uint32_t>& queue, Orientation& o) {
  const auto c = std::uint32_t(o.orientable.size());
  o.orientable.push_back(1);
  queue.clear();
  queue.push_back(seed);
  o.component[seed] = c;
  std::size_t flipped = 0;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::uint32_t f = queue[q];
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t s = 3 * f + i, t = other_side(edges, s);
      if (t == none) continue;
      const std::uint32_t g = t / 3;
      const bool same_direction = tri[f][i] == tri[g][t % 3];
      const std::uint8_t want = o.flip[f] ^ std::uint8_t(same_direction);
      if (o.component[g] == none) {
        o.component[g] = c;
        o.flip[g] = want;
        flipped += want;
        queue.push_back(g);
      } else if (o.flip[g] != want) {
        o.orientable[c] = 0;
      }
    }
  }
  if (2 * flipped > queue.size()) {
    for (std::uint32_t f : queue) o.flip[f] ^= 1;
    flipped = queue.size() - flipped;
  }
  return flipped;
}

// Orientation and components: breadth-first from the lowest unvisited face.
Orientation orient(const Triangles& tri, const EdgeSides& edges, BuildReport& report) {
  const std::size_t nf = tri.size();
  Orientation o{std::vector<std::uint8_t>(nf, 0), detail::huge_vector<std::uint32_t>(nf, none), {}};
  std::vector<std::uint32_t> queue;
  queue.reserve(nf);
  for (std::uint32_t seed = 0; seed < nf; ++seed)
    if (o.component[seed] == none) report.faces_flipped += orient_component(tri, edges, seed, queue, o);
  return o;
}

}  // namespace

class HalfedgeMeshBuilder {
 public:
  static BuiltMesh build(const TriangleSoup& soup, const BuildOptions& options);

 private:
  // The faces' halfedge cycles (reversed for flipped faces) and the per-face arrays.
  static void link_faces(HalfedgeMesh& m, const Triangles& tri, const EdgeSides& edges, Orientation&& o);
  // The boundary loops' exterior halfedges; throws TopologyError where more than two boundary
  // edges meet at a vertex.
  static void link_boundary_loops(HalfedgeMesh& m, const EdgeSides& edges, const std::string& source);
  // Twist bits, start darts and boundary flags.
  static void finish_edges_and_vertices(HalfedgeMesh& m, BuildReport& report);
};

BuiltMesh HalfedgeMeshBuilder::build(const TriangleSoup& soup, const BuildOptions& options) {
  Triangles tri = detail::huge_copy(soup.triangles);
  std::vector<Vec3> pos = detail::huge_copy(soup.positions);
  BuiltMesh out;
  BuildReport& report = out.report;
  report.source_vertex.resize(pos.size());
  std::iota(report.source_vertex.begin(), report.source_vertex.end(), 0u);

  EdgeSides edges = pair_sides(tri, pos, soup.source);
  split_fans(soup, options, edges, tri, pos, report);
  if (report.vertices_split > 0) edges = pair_sides(tri, pos, soup.source);
  Orientation orientation = orient(tri, edges, report);

  HalfedgeMesh& m = out.mesh;
  m.positions_ = std::move(pos);
  link_faces(m, tri, edges, std::move(orientation));
  link_boundary_loops(m, edges, soup.source);
  finish_edges_and_vertices(m, report);
  return out;
}

void HalfedgeMeshBuilder::link_faces(HalfedgeMesh& m, const Triangles& tri, const EdgeSides& edges, Orientation&& o) {
  const std::size_t nf = tri.size(), ne = edges.first.size(), nh = 2 * ne;
  m.next_ = detail::huge_vector(nh, Halfedge());
  m.prev_ = detail::huge_vector(nh, Halfedge());
  m.tail_ = detail::huge_vector(nh, Vertex());
  m.face_ = detail::huge_vector(nh, Face());
  m.twisted_.assign(ne, 0);
  m.face_corners_ = detail::huge_vector<std::array<Vertex, 3>>(nf);
  m.face_flipped_ = std::move(o.flip);
  m.face_component_ = std::move(o.component);
  m.component_orientable_ = std::move(o.orientable);
  m.face_halfedge_ = detail::huge_vector(nf, Halfedge());

  std::vector<std::uint32_t> side_halfedge = detail::huge_vector<std::uint32_t>(3 * nf);
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, std::uint32_t(ne)), [&](const tbb::blocked_range<std::uint32_t>& r) {
    for (std::uint32_t e = r.begin(); e != r.end(); ++e) {
      side_halfedge[edges.first[e]] = 2 * e;
      if (edges.second[e] != none) side_halfedge[edges.second[e]] = 2 * e + 1;
    }
  });
  const std::vector<std::uint8_t>& flip = m.face_flipped_;
  // Each halfedge belongs to one face, so the faces fill disjoint entries: in parallel.
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, std::uint32_t(nf)), [&](const tbb::blocked_range<std::uint32_t>& r) {
    for (std::uint32_t f = r.begin(); f != r.end(); ++f) {
      m.face_corners_[f] = {Vertex(tri[f][0]), Vertex(tri[f][1]), Vertex(tri[f][2])};
      for (std::uint32_t i = 0; i < 3; ++i) {
        const Halfedge h(side_halfedge[3 * f + i]);
        // A flipped face runs each side backwards, and its cycle visits the sides in reverse.
        m.tail_[h.idx()] = Vertex(flip[f] ? tri[f][(i + 1) % 3] : tri[f][i]);
        m.face_[h.idx()] = Face(f);
        const Halfedge n(side_halfedge[3 * f + (flip[f] ? (i + 2) % 3 : (i + 1) % 3)]);
        m.next_[h.idx()] = n;
        m.prev_[n.idx()] = h;
      }
      m.face_halfedge_[f] = Halfedge(side_halfedge[3 * f + (flip[f] ? 2 : 0)]);
    }
  });
}

void HalfedgeMeshBuilder::link_boundary_loops(HalfedgeMesh& m, const EdgeSides& edges, const std::string& source) {
  // Walk each loop as an undirected cycle (a manifold boundary vertex has exactly two boundary
  // edges) and direct its exterior halfedges along the walk.
  const std::size_t nf = m.face_count(), ne = edges.first.size();
  std::vector<std::array<std::uint32_t, 2>> vertex_boundary_edges(m.vertex_count(), {none, none});
  for (std::uint32_t e = 0; e < ne; ++e) {
    if (edges.second[e] != none) continue;
    const Halfedge h(2 * e);
    for (Vertex v : {m.tail(h), m.tip(h)}) {
      auto& slot = vertex_boundary_edges[v.idx()];
      if (slot[0] == none)
        slot[0] = e;
      else if (slot[1] == none)
        slot[1] = e;
      else
        throw TopologyError(source + ": non-manifold " + format_vertex(v.idx(), m.positions_[v.idx()]) +
                            ": more than two boundary edges meet there");
    }
  }
  std::vector<std::uint8_t> visited(ne, 0);
  for (std::uint32_t e0 = 0; e0 < ne; ++e0) {
    if (edges.second[e0] != none || visited[e0]) continue;
    const Face loop(std::uint32_t(nf + m.loop_halfedge_.size()));
    const Halfedge first(2 * e0 + 1);
    m.loop_halfedge_.push_back(first);
    m.face_halfedge_.push_back(first);
    m.tail_[first.idx()] = m.tip(Halfedge(2 * e0));
    m.face_[first.idx()] = loop;
    visited[e0] = 1;
    Halfedge cur = first;
    std::uint32_t at = m.tail(Halfedge(2 * e0)).idx();  // the tip of `cur`
    for (;;) {
      const auto& slot = vertex_boundary_edges[at];
      const std::uint32_t e = slot[0] == m.edge(cur).idx() ? slot[1] : slot[0];
      if (e == e0) {
        m.next_[cur.idx()] = first;
        m.prev_[first.idx()] = cur;
        break;
      }
      const Halfedge x(2 * e + 1), inner(2 * e);
      const Vertex ti = m.tail(inner), tp = m.tip(inner);
      m.tail_[x.idx()] = Vertex(at);
      m.face_[x.idx()] = loop;
      m.next_[cur.idx()] = x;
      m.prev_[x.idx()] = cur;
      visited[e] = 1;
      at = (ti.idx() == at ? tp : ti).idx();
      cur = x;
    }
  }
}

void HalfedgeMeshBuilder::finish_edges_and_vertices(HalfedgeMesh& m, BuildReport& report) {
  const std::size_t ne = m.twisted_.size(), nh = 2 * ne, nv = m.vertex_count();
  for (std::uint32_t e = 0; e < ne; ++e) {
    m.twisted_[e] = m.tail_[2 * e] == m.tail_[2 * e + 1];
    m.twisted_count_ += m.twisted_[e];
  }
  // Start darts: any outgoing halfedge inside; on the boundary the dart after the exterior one.
  m.vertex_dart_ = detail::huge_vector(nv, Dart{});
  m.vertex_boundary_.assign(nv, 0);
  for (std::uint32_t h = 0; h < nh; ++h) {
    const Vertex v = m.tail_[h];
    if (m.is_exterior(Halfedge(h))) {
      m.vertex_boundary_[v.idx()] = 1;
      m.vertex_dart_[v.idx()] = m.rotate(Dart{Halfedge(h), false});
    } else if (!m.vertex_dart_[v.idx()].h.valid()) {
      m.vertex_dart_[v.idx()] = Dart{Halfedge(h), false};
    }
  }
  for (std::uint32_t v = 0; v < nv; ++v) report.unreferenced_vertices += !m.vertex_dart_[v].h.valid();
}

BuiltMesh build_halfedge_mesh(const TriangleSoup& soup, const BuildOptions& options) {
  return HalfedgeMeshBuilder::build(soup, options);
}

}  // namespace geotrace
