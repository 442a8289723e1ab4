// The geotrace command-line program.
//
// Exit codes: 0 success; 1 bad input (unreadable or malformed mesh, non-manifold topology, bad
// seed or value); 2 usage error (unknown command or option, missing argument). Every error is
// one line on stderr.
#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>
#include <vector>
#include <string>

#include "geotrace/engine/info.h"
#include "geotrace/engine/model.h"
#include "geotrace/engine/seed.h"
#include "geotrace/mesh/errors.h"

namespace {

constexpr int exit_input_error = 1;
constexpr int exit_usage_error = 2;

int report(const char* kind, std::string message, int code) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  std::cerr << "geotrace: " << kind << ": " << message << "\n";
  return code;
}

// Options every command that loads a mesh shares.
struct MeshArguments {
  std::string path;
  std::string normals = "auto";
  std::string surface = "png1";
  std::string edge_plane = "corners";
  bool normalize = false;
  bool split_nonmanifold = false;

  void add_to(CLI::App& app) {
    app.add_option("MESH", path, "Mesh file (.obj, .ply, .off)")->required();
    app.add_option("--normals", normals, "Vertex normals: auto (the file's when complete), file, voronoi")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "file", "voronoi"}));
    app.add_option("--surface", surface, "Smooth surface over the mesh: png1 (G1) or pn (plain PN triangles, C0)")
        ->capture_default_str()
        ->check(CLI::IsMember({"png1", "pn"}));
    app.add_option("--edge-plane", edge_plane,
                   "PNG1 edge-plane normal from the edge's corner normals or the two face normals")
        ->capture_default_str()
        ->check(CLI::IsMember({"corners", "faces"}));
    app.add_flag("--normalize", normalize, "Scale the mesh into [-1,1]^3 (longest side 2, centred)");
    app.add_flag("--split-nonmanifold", split_nonmanifold,
                 "Split non-manifold vertices into one copy per fan instead of rejecting the mesh");
  }
  geotrace::Model load() const {
    return geotrace::load_model(path, {.normals = geotrace::parse_normal_source(normals),
                                       .normalize = normalize,
                                       .split_nonmanifold = split_nonmanifold,
                                       .surface = {.kind = surface == "pn" ? geotrace::SurfaceKind::pn
                                                                           : geotrace::SurfaceKind::png1,
                                                   .edge_normal = edge_plane == "faces" ? geotrace::EdgeNormal::faces
                                                                                        : geotrace::EdgeNormal::corners}});
  }
};

nlohmann::json to_json(const geotrace::Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

// `geotrace eval`: the flat point, the surface point and the surface normal at face points.
int run_eval(const geotrace::Model& model, const std::vector<std::string>& queries, bool json) {
  nlohmann::json results = nlohmann::json::array();
  std::ostringstream text;
  text.precision(17);
  for (const std::string& q : queries) {
    const geotrace::Seed seed = geotrace::parse_seed(q);
    if (seed.kind != geotrace::Seed::Kind::face)
      throw geotrace::InputError("--at '" + q + "': expected a face point f:FACE:B0,B1,B2");
    const geotrace::SurfacePoint p = geotrace::resolve_seed(model.mesh, seed);
    const auto& c = model.mesh.corners(p.face);
    const geotrace::Vec3 flat = p.bary[0] * model.mesh.position(c[0]) + p.bary[1] * model.mesh.position(c[1]) +
                                p.bary[2] * model.mesh.position(c[2]);
    const geotrace::SurfaceSample s = model.surface.eval(p);
    results.push_back({{"face", p.face.idx()},
                       {"bary", p.bary},
                       {"flat_xyz", to_json(flat)},
                       {"surface_xyz", to_json(s.position)},
                       {"normal", to_json(s.normal)}});
    text << "f:" << p.face.idx() << ":" << p.bary[0] << "," << p.bary[1] << "," << p.bary[2] << "  flat " << flat.x << " "
         << flat.y << " " << flat.z << "  surface " << s.position.x << " " << s.position.y << " " << s.position.z
         << "  normal " << s.normal.x << " " << s.normal.y << " " << s.normal.z << "\n";
  }
  if (json)
    std::cout << (results.size() == 1 ? results[0] : results).dump(2) << "\n";
  else
    std::cout << text.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"geotrace: geodesics from a point in any direction on triangle meshes"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every command");

  MeshArguments info_mesh;
  bool info_json = false;
  CLI::App* info = app.add_subcommand("info", "Topology and size of a mesh");
  info_mesh.add_to(*info);
  info->add_flag("--json", info_json, "Print one JSON object");

  MeshArguments eval_mesh;
  std::vector<std::string> eval_at;
  bool eval_json = false;
  CLI::App* eval = app.add_subcommand("eval", "Evaluate the smooth surface at face points");
  eval_mesh.add_to(*eval);
  eval->add_option("--at", eval_at, "A face point f:FACE:B0,B1,B2 (repeatable)")->required();
  eval->add_flag("--json", eval_json, "Print a JSON object (an array for several --at)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return report("usage error", std::string(e.what()) + " (see geotrace --help)", exit_usage_error);
  }

  try {
    if (info->parsed()) {
      const geotrace::Model model = info_mesh.load();
      if (info_json)
        std::cout << geotrace::info_json(model).dump(2) << "\n";
      else
        std::cout << geotrace::info_text(model);
    } else if (eval->parsed()) {
      for (const std::string& q : eval_at) geotrace::parse_seed(q);  // bad syntax fails before loading
      run_eval(eval_mesh.load(), eval_at, eval_json);
    }
    std::cout.flush();
    if (!std::cout) return report("error", "cannot write to standard output", exit_input_error);
  } catch (const geotrace::Error& e) {
    return report("error", e.what(), exit_input_error);
  } catch (const std::exception& e) {
    return report("internal error", e.what(), exit_input_error);
  }
  return 0;
}
