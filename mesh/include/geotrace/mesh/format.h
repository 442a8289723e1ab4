// Pieces of one-line error messages, formatted the same way everywhere.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

// A number with 9 significant digits ("0.001", "1e+300", "nan").
std::string format_number(double x);
// "(x, y, z)" with 9 significant digits.
std::string format_point(const Vec3& p);
// "vertex 12 (x, y, z)".
std::string format_vertex(std::uint32_t v, const Vec3& p);
// A token quoted for a message: at most 40 characters, bytes other than printable ASCII as '?'.
std::string quoted(std::string_view token);

}  // namespace geotrace
