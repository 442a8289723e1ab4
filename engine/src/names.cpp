#include "geotrace/engine/names.h"

#include <cmath>
#include <exception>

#include "geotrace/mesh/errors.h"

namespace geotrace {

NormalSource parse_normal_source(const std::string& name) {
  if (const std::optional<NormalSource> source = parse_enum<NormalSource>(name)) return *source;
  const std::vector<std::string> names = enum_names<NormalSource>();
  std::string choices;
  for (std::size_t i = 0; i < names.size(); ++i)
    choices += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  throw InputError("unknown normal source '" + name + "' (expected " + choices + ")");
}

std::optional<Quantity> parse_quantity(const std::string& text, std::initializer_list<std::string_view> units) {
  Quantity q;
  std::string number = text;
  for (const std::string_view unit : units)
    if (number.size() > unit.size() && number.ends_with(unit)) {
      q.unit = unit;
      number.resize(number.size() - unit.size());
      break;
    }
  std::size_t used = 0;
  try {
    q.value = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (number.empty() || used != number.size() || !std::isfinite(q.value)) return std::nullopt;
  return q;
}

std::optional<Length> parse_length(const std::string& text) {
  const std::optional<Quantity> q = parse_quantity(text, {"h"});
  if (!q) return std::nullopt;
  return q->unit == "h" ? Length::relative(q->value) : Length::absolute(q->value);
}

// A value outside the enum can only come from a corrupted path: it reads as the failure it is.
const char* to_string(Termination t) noexcept { return enum_name(t, "degenerate"); }
const char* to_string(Method m) noexcept { return enum_name(m); }
const char* to_string(Projection p) noexcept { return enum_name(p); }
const char* to_string(NormalSource s) noexcept { return enum_name(s); }
const char* to_string(SurfaceKind k) noexcept { return enum_name(k); }
const char* to_string(EdgeNormal e) noexcept { return enum_name(e); }

}  // namespace geotrace
