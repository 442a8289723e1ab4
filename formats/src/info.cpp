#include "geotrace/formats/info.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "geotrace/engine/names.h"
#include "geotrace/mesh/stats.h"
#include "json.h"

namespace geotrace {

namespace {

// How many vertices kept their Voronoi normal for each reason (normal_fit.h), the reasons by name.
nlohmann::json fit_fallback_counts(const CornerNormals& normals) {
  nlohmann::json reasons = nlohmann::json::object();
  for (std::size_t k = 1; k < fit_fallback_reasons; ++k)
    reasons[to_string(FitFallback(k))] = normals.fit_fallbacks[k];
  return reasons;
}

// What the normal repair did (normal_repair.h); applied false and zeros where it was off.
nlohmann::json repair_json(const NormalRepairReport& r) {
  nlohmann::json reasons = nlohmann::json::object();
  for (std::size_t i = 0; i < repair_reasons; ++i) reasons[to_string(RepairReason(i))] = r.reasons[i];
  return {{"applied", r.applied},
          {"folded_corners_before", r.folded_corners_before},
          {"invalid_patches_before", r.invalid_patches_before},
          {"vertices", r.vertices},
          {"corners", r.corners},
          {"reasons", reasons},
          {"blended", r.blended},
          {"split", r.split},
          {"patches_checked", r.patches_checked},
          {"rounds", r.rounds},
          {"invalid_patches_after", r.invalid_patches_after}};
}

nlohmann::json info_document(const Model& model) {
  const MeshStats s = compute_stats(model.mesh());
  nlohmann::json components = nlohmann::json::array();
  for (const ComponentStats& c : s.components) {
    components.push_back({{"vertices", c.vertices},
                          {"edges", c.edges},
                          {"faces", c.faces},
                          {"boundary_loops", c.boundary_loops},
                          {"euler_characteristic", c.euler_characteristic},
                          {"orientable", c.orientable},
                          {"closed", c.closed},
                          {"genus", c.genus ? nlohmann::json(*c.genus) : nlohmann::json(nullptr)}});
  }
  return {
      {"file", model.path()},
      {"vertices", s.vertices},
      {"referenced_vertices", s.referenced_vertices},
      {"unreferenced_vertices", model.report().unreferenced_vertices},
      {"faces", s.faces},
      {"edges", s.edges},
      {"boundary_edges", s.boundary_edges},
      {"components", s.components.size()},
      {"boundary_loops", s.boundary_loops},
      {"euler_characteristic", s.euler_characteristic},
      {"orientable", s.orientable},
      {"manifold", model.report().vertices_split == 0},
      {"vertices_split", model.report().vertices_split},
      {"faces_flipped", model.report().faces_flipped},
      {"twisted_edges", s.twisted_edges},
      {"mean_edge_length", s.mean_edge_length},
      {"bbox_min", to_json(s.bbox_min)},
      {"bbox_max", to_json(s.bbox_max)},
      {"scale", model.scale()},
      {"normals", to_string(model.normals().source)},
      {"file_has_normals", model.file_has_normals()},
      {"normal_fallback_corners", model.normals().fallback_corners},
      {"normal_fit_fallbacks", model.normals().fit_fallback_vertices()},
      {"normal_fit_fallback_reasons", fit_fallback_counts(model.normals())},
      {"surface", to_string(model.surface().kind())},
      {"folded_corners", model.surface().folded_corners()},
      {"normal_repair", repair_json(model.normal_repair())},
      {"crease_edges", model.surface().crease_edges()},
      {"component_details", components},
  };
}

}  // namespace

std::string info_json(const Model& model) { return info_document(model).dump(2) + "\n"; }

std::string info_text(const Model& model) {
  const MeshStats s = compute_stats(model.mesh());
  std::ostringstream o;
  o.precision(9);
  auto row = [&o](const char* key) -> std::ostream& {
    o << key;
    for (std::size_t n = std::char_traits<char>::length(key); n < 22; ++n) o << ' ';
    return o;
  };
  row("file") << model.path() << "\n";
  row("vertices") << s.vertices << " (" << model.report().unreferenced_vertices << " unreferenced)\n";
  row("faces") << s.faces << "\n";
  row("edges") << s.edges << " (" << s.boundary_edges << " on the boundary, " << s.twisted_edges << " twisted)\n";
  row("components") << s.components.size() << "\n";
  row("boundary loops") << s.boundary_loops << "\n";
  row("euler characteristic") << s.euler_characteristic << "\n";
  for (std::size_t c = 0; c < s.components.size(); ++c) {
    const ComponentStats& cs = s.components[c];
    o << "  component " << c << ": " << cs.faces << " faces, chi " << cs.euler_characteristic << ", "
      << (cs.orientable ? "orientable" : "non-orientable") << ", ";
    if (cs.closed)
      o << "closed, " << (cs.orientable ? "genus " : "non-orientable genus ") << *cs.genus << "\n";
    else
      o << cs.boundary_loops << " boundary loop" << (cs.boundary_loops == 1 ? "" : "s") << "\n";
  }
  row("orientable") << (s.orientable ? "yes" : "no") << "\n";
  row("manifold") << (model.report().vertices_split == 0 ? "yes" : "no") ;
  if (model.report().vertices_split > 0) o << " (" << model.report().vertices_split << " vertex copies split off)";
  o << "\n";
  row("faces flipped") << model.report().faces_flipped << "\n";
  row("normals") << to_string(model.normals().source);
  if (model.normals().fallback_corners > 0) o << " (" << model.normals().fallback_corners << " corners use the face normal)";
  if (model.normals().fit_fallback_vertices() > 0) o << " (" << model.normals().fit_fallback_vertices() << " vertices keep the Voronoi normal)";
  o << "\n";
  row("surface") << to_string(model.surface().kind()) << " (" << model.surface().folded_corners()
                  << " folded corners use the face normal, " << model.surface().crease_edges() << " crease edges)\n";
  const NormalRepairReport& r = model.normal_repair();
  row("normal repair");
  if (!r.applied) {
    o << "off\n";
  } else {
    o << r.vertices << " vertices (" << r.corners << " corners): ";
    for (std::size_t i = 0; i < repair_reasons; ++i) o << (i ? ", " : "") << r.reasons[i] << " " << to_string(RepairReason(i));
    o << "; " << r.blended << " blended, " << r.split << " split; " << r.folded_corners_before << " folded corners and "
      << r.invalid_patches_before << " invalid patches before, " << r.invalid_patches_after << " after\n";
  }
  row("mean edge length") << s.mean_edge_length << "\n";
  row("bbox min") << s.bbox_min.x << " " << s.bbox_min.y << " " << s.bbox_min.z << "\n";
  row("bbox max") << s.bbox_max.x << " " << s.bbox_max.y << " " << s.bbox_max.z << "\n";
  if (model.scale() != 1.0) row("normalized, scale") << model.scale() << "\n";
  return o.str();
}

}  // namespace geotrace
