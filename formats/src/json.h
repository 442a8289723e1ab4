// JSON pieces shared by the writers of formats/ (private: nlohmann::json never reaches a header
// that others include).
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

// [x, y, z]
inline nlohmann::json to_json(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

// Whether `folder` holds a meta.json whose "format" is `format`: an output of ours, which a later
// run may replace (AtomicFolder's test).
inline bool has_meta_format(const std::filesystem::path& folder, const char* format) {
  std::ifstream in(folder / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(in, nullptr, false);
  return meta.is_object() && meta.value("format", "") == format;
}

}  // namespace geotrace
