// Typed 32-bit element handles: an index with a tag, no mesh pointer, no implicit conversion
// to integers and no comparison across element kinds.
#pragma once

#include <compare>
#include <cstdint>
#include <functional>
#include <limits>

namespace geotrace {

template <class Tag>
class Handle {
 public:
  using Index = std::uint32_t;
  static constexpr Index invalid_index = std::numeric_limits<Index>::max();

  constexpr Handle() noexcept = default;
  constexpr explicit Handle(Index i) noexcept : idx_(i) {}

  constexpr Index idx() const noexcept { return idx_; }
  constexpr bool valid() const noexcept { return idx_ != invalid_index; }

  friend constexpr auto operator<=>(Handle, Handle) noexcept = default;

 private:
  Index idx_ = invalid_index;
};

struct VertexTag {};
struct HalfedgeTag {};
struct EdgeTag {};
struct FaceTag {};

using Vertex = Handle<VertexTag>;
using Halfedge = Handle<HalfedgeTag>;
using Edge = Handle<EdgeTag>;
// Face ids below face_count() are the input's triangles; ids from face_count() on are the
// boundary loops (the exterior "faces" the exterior halfedges circulate).
using Face = Handle<FaceTag>;

}  // namespace geotrace

template <class Tag>
struct std::hash<geotrace::Handle<Tag>> {
  std::size_t operator()(geotrace::Handle<Tag> h) const noexcept { return std::hash<std::uint32_t>()(h.idx()); }
};
