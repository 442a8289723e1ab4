// What `geotrace info` prints about a model, as JSON and as text.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "geotrace/engine/model.h"

namespace geotrace {

nlohmann::json info_json(const Model& model);
std::string info_text(const Model& model);

}  // namespace geotrace
