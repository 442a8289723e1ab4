// An immutable half-edge mesh of a (possibly non-orientable, possibly bounded) triangulated
// 2-manifold, built once by build_halfedge_mesh() and then read concurrently without locks.
//
// Connectivity lives in flat arrays. Halfedges come in twin pairs: twin(h) = h ^ 1,
// edge(h) = h >> 1. Every face has its own cyclic orientation (next/prev); so does every
// boundary loop, whose exterior halfedges are stored as faces numbered face_count() and up, so
// every halfedge has a twin and walks never special-case the boundary.
//
// An edge is twisted when its two halfedges run the same direction (tail(h) == tail(twin(h))):
// the gluing reverses orientation there, as on a Moebius strip or Klein bottle. Vertex walks go
// through darts (a halfedge plus a side bit) so that every walk respects the twist; on an oriented
// mesh the rotation reduces to twin(prev(h)).
#pragma once

#include <array>
#include <cstdint>
#include <iterator>
#include <span>
#include <type_traits>
#include <vector>

#include "geotrace/mesh/handles.h"
#include "geotrace/mesh/surface_point.h"
#include "geotrace/mesh/vec3.h"

namespace geotrace {

// A halfedge seen from its tail vertex, plus whether the walk around that vertex currently
// travels against the halfedge's face orientation. A vertex's disc is always orientable, so two
// darts of one walk have equal `flipped` bits exactly when their faces wind alike around the
// vertex (the start dart itself may be flipped: on a boundary vertex next to a twisted boundary
// edge no unflipped dart can start the fan).
struct Dart {
  Halfedge h;
  bool flipped = false;
  friend constexpr bool operator==(const Dart&, const Dart&) noexcept = default;
};

namespace detail {
[[noreturn]] void throw_not_a_corner(std::uint64_t vertex, std::uint64_t face);
}

// The place (0, 1 or 2) of vertex v among a triangle's three corners. Throws std::logic_error
// naming v and `face` when v is none of them: a caller's bookkeeping is broken, and a plausible
// index would hide it. HalfedgeMesh::corner() for a mesh's faces; the builder uses it on the
// soup's triangles (V = std::uint32_t) before the mesh exists.
template <class V>
int corner_of(const std::array<V, 3>& corners, V v, std::uint64_t face) {
  for (int i = 0; i < 3; ++i)
    if (corners[i] == v) return i;
  if constexpr (std::is_integral_v<V>)
    detail::throw_not_a_corner(v, face);
  else
    detail::throw_not_a_corner(v.idx(), face);
}

class HalfedgeMesh {
 public:
  class DartRange;

  HalfedgeMesh() = default;

  // --- sizes -------------------------------------------------------------------------------
  std::size_t vertex_count() const noexcept { return positions_.size(); }
  std::size_t face_count() const noexcept { return face_corners_.size(); }
  std::size_t edge_count() const noexcept { return twisted_.size(); }
  std::size_t halfedge_count() const noexcept { return tail_.size(); }
  std::size_t boundary_loop_count() const noexcept { return loop_halfedge_.size(); }
  std::size_t twisted_edge_count() const noexcept { return twisted_count_; }

  // --- halfedge navigation (debug-asserted in callers' hot loops, never checked here) --------
  static constexpr Halfedge twin(Halfedge h) noexcept { return Halfedge(h.idx() ^ 1u); }
  static constexpr Edge edge(Halfedge h) noexcept { return Edge(h.idx() >> 1); }
  // The edge's first halfedge, always interior.
  static constexpr Halfedge halfedge(Edge e) noexcept { return Halfedge(e.idx() << 1); }
  Halfedge next(Halfedge h) const noexcept { return next_[h.idx()]; }
  Halfedge prev(Halfedge h) const noexcept { return prev_[h.idx()]; }
  Vertex tail(Halfedge h) const noexcept { return tail_[h.idx()]; }
  Vertex tip(Halfedge h) const noexcept { return tail_[next_[h.idx()].idx()]; }
  // The face of h; ids >= face_count() are boundary loops.
  Face face(Halfedge h) const noexcept { return face_[h.idx()]; }
  bool is_exterior(Halfedge h) const noexcept { return face_[h.idx()].idx() >= face_count(); }
  bool twisted(Edge e) const noexcept { return twisted_[e.idx()] != 0; }
  bool is_boundary(Edge e) const noexcept { return is_exterior(twin(halfedge(e))); }

  // --- faces -------------------------------------------------------------------------------
  // A halfedge of face f; for a triangle, the one whose tail is corners(f)[0].
  Halfedge halfedge(Face f) const noexcept { return face_halfedge_[f.idx()]; }
  bool is_boundary_loop(Face f) const noexcept { return f.idx() >= face_count(); }
  // The face's corners in the input file's order. Barycentric coordinates refer to these.
  const std::array<Vertex, 3>& corners(Face f) const noexcept { return face_corners_[f.idx()]; }
  // Every face's corners, indexed by face: a flat triangle list (Embree's index buffer).
  std::span<const std::array<Vertex, 3>> face_corners() const noexcept { return face_corners_; }
  // True when the face's half-edge cycle runs against the input's corner order, because the
  // builder re-oriented the face to agree with its neighbours.
  bool flipped(Face f) const noexcept { return face_flipped_[f.idx()] != 0; }
  // The halfedge of face f whose tail is corners(f)[i].
  Halfedge corner_halfedge(Face f, int i) const noexcept;
  // The halfedge of face f along its side opposite corner k (between corners k + 1 and k + 2,
  // in the face's own winding).
  Halfedge opposite_halfedge(Face f, int k) const noexcept { return next(corner_halfedge(f, k)); }
  // Which input corner of face f is vertex v (0, 1 or 2); throws std::logic_error if v is not
  // one of its corners (corner_of).
  int corner(Face f, Vertex v) const { return corner_of(face_corners_[f.idx()], v, f.idx()); }
  // Which input corner of face(h) is tail(h) (0, 1 or 2); h must be interior.
  int corner_index(Halfedge h) const { return corner(face(h), tail(h)); }
  // The vertices two faces share, in f's corner order: up to three, for two faces on the same
  // three vertices.
  struct SharedVertices {
    std::array<Vertex, 3> vertices;
    int count = 0;
  };
  SharedVertices shared_vertices(Face f, Face g) const noexcept;
  // Unit normal of the face in its own half-edge orientation.
  Vec3 face_normal(Face f) const noexcept;
  // The point of the flat mesh at p: sum of p.bary[i] * corners(p.face)[i].
  Vec3 position(const SurfacePoint& p) const noexcept {
    const auto& c = face_corners_[p.face.idx()];
    return p.bary[0] * position(c[0]) + p.bary[1] * position(c[1]) + p.bary[2] * position(c[2]);
  }
  double face_area(Face f) const noexcept;
  // The boundary-loop "face" of loop i, and one of its exterior halfedges.
  Face boundary_loop(std::size_t i) const noexcept { return Face(std::uint32_t(face_count() + i)); }
  Halfedge halfedge_of_loop(std::size_t i) const noexcept { return loop_halfedge_[i]; }

  // --- vertices ----------------------------------------------------------------------------
  const std::vector<Vec3>& positions() const noexcept { return positions_; }
  const Vec3& position(Vertex v) const noexcept { return positions_[v.idx()]; }
  // An outgoing interior halfedge that starts v's fan (the first face after the boundary on a
  // boundary vertex); invalid for a vertex no face uses.
  Halfedge halfedge(Vertex v) const noexcept { return vertex_dart_[v.idx()].h; }
  Dart start_dart(Vertex v) const noexcept { return vertex_dart_[v.idx()]; }
  bool is_referenced(Vertex v) const noexcept { return vertex_dart_[v.idx()].h.valid(); }
  bool is_boundary(Vertex v) const noexcept { return vertex_boundary_[v.idx()] != 0; }

  // The next dart counter-clockwise about tail(d.h), in the sense of the walk's start face.
  Dart rotate(Dart d) const noexcept;
  // Every halfedge leaving v (exterior ones included), in rotation order from start_dart(v).
  DartRange outgoing(Vertex v) const noexcept;
  // The darts of v's interior faces, in rotation order; stops at the boundary.
  DartRange faces_around(Vertex v) const noexcept;

  // --- components --------------------------------------------------------------------------
  // Edge-connected components of the faces.
  std::size_t component_count() const noexcept { return component_orientable_.size(); }
  std::uint32_t component(Face f) const noexcept { return face_component_[f.idx()]; }
  bool component_orientable(std::size_t c) const noexcept { return component_orientable_[c] != 0; }
  bool orientable() const noexcept;

  // Checks every connectivity invariant (twins, next/prev cycles, tails, twist bits, boundary
  // loops, vertex fans, face corners); throws std::logic_error naming the element at fault.
  void validate() const;

 private:
  friend class HalfedgeMeshBuilder;
  // The parts of validate(), in its order.
  void validate_halfedges() const;
  void validate_faces() const;
  void validate_boundary_loops() const;
  void validate_vertex_fans() const;

  std::vector<Vec3> positions_;
  // per halfedge
  std::vector<Halfedge> next_, prev_;
  std::vector<Vertex> tail_;
  std::vector<Face> face_;
  // per edge
  std::vector<std::uint8_t> twisted_;
  std::size_t twisted_count_ = 0;
  // per face (triangles only)
  std::vector<std::array<Vertex, 3>> face_corners_;
  std::vector<std::uint8_t> face_flipped_;
  std::vector<std::uint32_t> face_component_;
  // per face including boundary loops
  std::vector<Halfedge> face_halfedge_;
  // per boundary loop
  std::vector<Halfedge> loop_halfedge_;
  // per vertex
  std::vector<Dart> vertex_dart_;
  std::vector<std::uint8_t> vertex_boundary_;
  // per component
  std::vector<std::uint8_t> component_orientable_;
};

// A forward range of darts around one vertex (see outgoing() and faces_around()).
class HalfedgeMesh::DartRange {
 public:
  class iterator {
   public:
    using value_type = Dart;
    using difference_type = std::ptrdiff_t;
    using iterator_category = std::forward_iterator_tag;

    iterator() = default;
    Dart operator*() const noexcept { return current_; }
    iterator& operator++() noexcept {
      current_ = mesh_->rotate(current_);
      if (current_ == start_ || (interior_only_ && mesh_->is_exterior(current_.h))) mesh_ = nullptr;
      return *this;
    }
    iterator operator++(int) noexcept {
      iterator old = *this;
      ++*this;
      return old;
    }
    bool operator==(const iterator& o) const noexcept {
      return mesh_ == o.mesh_ && (mesh_ == nullptr || current_ == o.current_);
    }

   private:
    friend class DartRange;
    iterator(const HalfedgeMesh* m, Dart start, bool interior_only) noexcept
        : mesh_(start.h.valid() ? m : nullptr), start_(start), current_(start), interior_only_(interior_only) {}
    const HalfedgeMesh* mesh_ = nullptr;  // null at the end
    Dart start_, current_;
    bool interior_only_ = false;
  };

  iterator begin() const noexcept { return iterator(mesh_, start_, interior_only_); }
  iterator end() const noexcept { return iterator(); }

 private:
  friend class HalfedgeMesh;
  DartRange(const HalfedgeMesh* m, Dart start, bool interior_only) noexcept
      : mesh_(m), start_(start), interior_only_(interior_only) {}
  const HalfedgeMesh* mesh_;
  Dart start_;
  bool interior_only_;
};

inline Dart HalfedgeMesh::rotate(Dart d) const noexcept {
  if (!d.flipped) {  // cross the edge of prev(h), the other edge of this face at the vertex
    const Halfedge t = twin(prev(d.h));
    return twisted(edge(t)) ? Dart{next(t), true} : Dart{t, false};
  }
  const Halfedge t = twin(d.h);  // walking against the face: cross the edge of h itself
  return twisted(edge(t)) ? Dart{t, false} : Dart{next(t), true};
}

inline HalfedgeMesh::DartRange HalfedgeMesh::outgoing(Vertex v) const noexcept {
  return DartRange(this, vertex_dart_[v.idx()], false);
}
inline HalfedgeMesh::DartRange HalfedgeMesh::faces_around(Vertex v) const noexcept {
  return DartRange(this, vertex_dart_[v.idx()], true);
}

}  // namespace geotrace
