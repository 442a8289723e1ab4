// The geotrace command-line program.
//
// Exit codes: 0 success; 1 bad input (unreadable or malformed mesh, non-manifold topology, bad
// seed or value); 2 usage error (unknown command or option, missing argument). Every error is
// one line on stderr.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

#include "geotrace/engine/info.h"
#include "geotrace/engine/model.h"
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
  bool normalize = false;
  bool split_nonmanifold = false;

  void add_to(CLI::App& app) {
    app.add_option("MESH", path, "Mesh file (.obj, .ply, .off)")->required();
    app.add_option("--normals", normals, "Vertex normals: auto (the file's when complete), file, voronoi")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "file", "voronoi"}));
    app.add_flag("--normalize", normalize, "Scale the mesh into [-1,1]^3 (longest side 2, centred)");
    app.add_flag("--split-nonmanifold", split_nonmanifold,
                 "Split non-manifold vertices into one copy per fan instead of rejecting the mesh");
  }
  geotrace::Model load() const {
    return geotrace::load_model(path, {.normals = geotrace::parse_normal_source(normals),
                                       .normalize = normalize,
                                       .split_nonmanifold = split_nonmanifold});
  }
};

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
