// A point on a mesh as plain data: a face and barycentric coordinates in the face's input corner
// order (l0 + l1 + l2 = 1). The flat point is sum l_i * corner_i; the curved one is the patch of
// that face evaluated at the same coordinates.
#pragma once

#include <array>

#include "geotrace/mesh/handles.h"

namespace geotrace {

struct SurfacePoint {
  Face face;
  std::array<double, 3> bary{1.0, 0.0, 0.0};
};

}  // namespace geotrace
