// The names of the library's enums, as the command line accepts them and the outputs write them:
// one table per enum, the single source of truth. Front ends take their lists of allowed values
// from enum_names<E>(), parse with parse_enum<E>() and write with to_string().
#pragma once

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geotrace/engine/path.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/surface/png1.h"

namespace geotrace {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

// EnumTable<E>::entries: every value of E once, with its name, in the order lists show them.
template <class E>
struct EnumTable;

template <>
struct EnumTable<Method> {
  static constexpr std::array<EnumName<Method>, 2> entries{{{Method::png1, "png1"}, {Method::straightest, "straightest"}}};
};
template <>
struct EnumTable<Projection> {
  static constexpr std::array<EnumName<Projection>, 2> entries{
      {{Projection::normal, "normal"}, {Projection::parametric, "parametric"}}};
};
template <>
struct EnumTable<Termination> {
  static constexpr std::array<EnumName<Termination>, 4> entries{{{Termination::length, "length"},
                                                                 {Termination::boundary, "boundary"},
                                                                 {Termination::max_steps, "max_steps"},
                                                                 {Termination::degenerate, "degenerate"}}};
};
template <>
struct EnumTable<NormalSource> {
  static constexpr std::array<EnumName<NormalSource>, 4> entries{{{NormalSource::automatic, "auto"},
                                                                  {NormalSource::file, "file"},
                                                                  {NormalSource::voronoi, "voronoi"},
                                                                  {NormalSource::fitted, "fitted"}}};
};
template <>
struct EnumTable<SurfaceKind> {
  static constexpr std::array<EnumName<SurfaceKind>, 2> entries{{{SurfaceKind::png1, "png1"}, {SurfaceKind::pn, "pn"}}};
};
template <>
struct EnumTable<EdgeNormal> {
  static constexpr std::array<EnumName<EdgeNormal>, 2> entries{
      {{EdgeNormal::corners, "corners"}, {EdgeNormal::faces, "faces"}}};
};

// The value named `name`, or nullopt when no value has that name.
template <class E>
constexpr std::optional<E> parse_enum(std::string_view name) noexcept {
  for (const EnumName<E>& e : EnumTable<E>::entries)
    if (name == e.name) return e.value;
  return std::nullopt;
}

// The name of `value`, or `unknown` for a value outside the table.
template <class E>
constexpr const char* enum_name(E value, const char* unknown = "unknown") noexcept {
  for (const EnumName<E>& e : EnumTable<E>::entries)
    if (e.value == value) return e.name;
  return unknown;
}

// Every name of E, in table order.
template <class E>
std::vector<std::string> enum_names() {
  std::vector<std::string> names;
  for (const EnumName<E>& e : EnumTable<E>::entries) names.emplace_back(e.name);
  return names;
}

// "auto", "file", "voronoi" or "fitted" (the table above); throws InputError naming the choices otherwise.
NormalSource parse_normal_source(const std::string& name);

// A number with an optional unit suffix, "0.0625h" or "1.5px": the number std::stod reads from
// the whole text before the suffix, finite; the suffix one of `units` (tried in order, each only
// when a number precedes it), or empty when none ends the text. nullopt when no such number.
struct Quantity {
  double value = 0.0;
  std::string_view unit;
};
std::optional<Quantity> parse_quantity(const std::string& text, std::initializer_list<std::string_view> units);

// A length as the command line and the Python module write it: "0.0625h" (a multiple of the
// mean edge length h) or "0.01" (absolute), of either sign; nullopt when the text is neither.
std::optional<Length> parse_length(const std::string& text);

// The name of a value; to_string(Termination) is declared with its enum in path.h.
const char* to_string(Method m) noexcept;
const char* to_string(Projection p) noexcept;
const char* to_string(NormalSource s) noexcept;
const char* to_string(SurfaceKind k) noexcept;
const char* to_string(EdgeNormal e) noexcept;

}  // namespace geotrace
