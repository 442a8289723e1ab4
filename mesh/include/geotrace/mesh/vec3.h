// Small double-precision 3-vector used throughout geotrace.
#pragma once

#include <cmath>

namespace geotrace {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr double operator[](int i) const noexcept { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3& operator+=(const Vec3& b) noexcept { x += b.x; y += b.y; z += b.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& b) noexcept { x -= b.x; y -= b.y; z -= b.z; return *this; }
  constexpr Vec3& operator*=(double s) noexcept { x *= s; y *= s; z *= s; return *this; }
  friend constexpr bool operator==(const Vec3& a, const Vec3& b) noexcept {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend constexpr bool operator!=(const Vec3& a, const Vec3& b) noexcept { return !(a == b); }
};

constexpr Vec3 operator+(Vec3 a, const Vec3& b) noexcept { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) noexcept { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) noexcept { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) noexcept { return a *= s; }
constexpr Vec3 operator*(double s, Vec3 a) noexcept { return a *= s; }
constexpr Vec3 operator/(const Vec3& a, double s) noexcept { return {a.x / s, a.y / s, a.z / s}; }

constexpr double dot(const Vec3& a, const Vec3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double norm2(const Vec3& a) noexcept { return dot(a, a); }
inline double norm(const Vec3& a) noexcept { return std::sqrt(dot(a, a)); }
// Unit vector along a; the zero vector stays zero (callers that care test the length first).
inline Vec3 normalize(const Vec3& a) noexcept {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec3{};
}
inline bool is_finite(const Vec3& a) noexcept {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
// The part of v in the plane with unit normal n: v - (v.n) n.
constexpr Vec3 tangential_part(const Vec3& v, const Vec3& n) noexcept { return v - dot(v, n) * n; }
// tangential_part() where the result may be short against v (v within a few degrees of the unit
// normal n): one projection leaves a residue along n of ~1e-16 |v|, which is 1e-16 |v| / |t| of
// the unit tangent t; below |t| = 1e-3 |v| the residue is projected out once more.
inline Vec3 tangential_part_accurate(const Vec3& v, const Vec3& n) noexcept {
  const Vec3 t = tangential_part(v, n);
  return dot(t, t) < 1e-6 * dot(v, v) ? tangential_part(t, n) : t;
}

}  // namespace geotrace
