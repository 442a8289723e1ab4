#include "geotrace/mesh/format.h"

#include <sstream>

namespace geotrace {

std::string format_number(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

std::string format_point(const Vec3& p) {
  std::ostringstream s;
  s.precision(9);
  s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

std::string format_vertex(std::uint32_t v, const Vec3& p) { return "vertex " + std::to_string(v) + " " + format_point(p); }

std::string quoted(std::string_view token) {
  constexpr std::size_t max_chars = 40;
  std::string q(1, '\'');  // built by appending: GCC 12 misreports `"'" + std::string` (-Wrestrict)
  for (const char c : token.substr(0, max_chars)) q += c >= 0x20 && c < 0x7f ? c : '?';
  if (token.size() > max_chars) q += "...";
  q += '\'';
  return q;
}

}  // namespace geotrace
