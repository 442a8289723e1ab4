// Numbers appended to byte buffers in little-endian order, as the npy files' descr strings ('<')
// say (private to formats/).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <string>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

template <class T>
void put(std::string& out, T v) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
  out.append(b.data(), b.size());
}

inline void put(std::string& out, const Vec3& v) {
  put(out, v.x);
  put(out, v.y);
  put(out, v.z);
}

}  // namespace geotrace
