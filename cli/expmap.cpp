// `geotrace expmap`: local geodesic polar coordinates around one seed or many, written as an OBJ
// with vt (one seed) or as sparse tables streamed in seed order (npy folder, CSV).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include "command.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/names.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/atomic_file.h"
#include "geotrace/formats/expmap_obj.h"
#include "geotrace/formats/expmap_writer.h"
#include "geotrace/mesh/errors.h"
#include "options.h"
#include "seeds.h"

namespace geotrace::cli {

namespace {

enum class MapFormat { obj, npy, csv };

// "auto" or a whole number of rays, >= 3.
int parse_directions(const std::string& text) {
  if (text == "auto") return 0;
  const std::optional<Quantity> n = parse_quantity(text, {});
  if (!n || n->value != std::floor(n->value) || !(n->value >= 3 && n->value <= 1e6))
    throw InputError("expected auto or a whole number of rays from 3 to 1000000, got '" + text + "'");
  return int(n->value);
}

class ExpmapCommand : public Command {
 public:
  CLI::App& add_to(CLI::App& app) override {
    CLI::App* expmap = app.add_subcommand(
        "expmap", "Exponential maps: local geodesic polar coordinates around one seed (OBJ with vt) or many (npy, csv)");
    mesh_.add_to(*expmap);
    seeds_.add_to(*expmap);
    expmap->add_flag("--all-vertices", all_vertices_, "Every vertex a face uses as a seed, in index order");
    expmap->add_option("--radius", radius_, "Geodesic radius of the disc: absolute, or a multiple of h (5h)")->required();
    expmap->add_option("--directions", directions_,
                       "Radial geodesics per seed: auto (neighbouring rays at most 3/2 h apart at the radius, more rays "
                       "where they spread) or N >= 3")
        ->capture_default_str()
        ->check(CLI::Validator(
            [](std::string& text) {
              try {
                parse_directions(text);
                return std::string();
              } catch (const InputError& e) {
                return std::string(e.what());
              }
            },
            "auto|N"));
    expmap->add_option("--step", step_,
                       "Step: auto (error-controlled, the rays sampled every 0.25h) or a fixed step, a multiple of h "
                       "(0.0625h) or absolute, which is also the sample spacing")
        ->capture_default_str();
    expmap->add_option("--tolerance", tolerance_, "--step auto: local error bound of a step, a multiple of h or absolute")
        ->capture_default_str();
    expmap->add_option("--method", method_, "png1 or straightest")->capture_default_str()->check(is_name_of<Method>());
    expmap->add_option("--threads", threads_, "Threads (default: all cores)")->check(CLI::Range(1, 65536));
    expmap->add_option("--format", format_,
                       "obj (one seed: the mesh with vt = polar coordinates), npy (a folder: offsets, vertex, uv, frame, "
                       "unmapped, ray_count, meta.json) or csv (seed,vertex,u,v); default: from --out's extension (.obj, "
                       ".csv), else npy")
        ->check(CLI::IsMember({"obj", "npy", "csv"}));
    expmap->add_option("--out", out_, "Output: an OBJ or CSV file, or the folder of --format npy")->required();
    expmap->add_flag("--quiet", quiet_, "Nothing on stderr but errors (no summary line)");
    return *expmap;
  }

  std::string flag(const std::string& option) const override { return option == "count" ? "--random-seeds" : ""; }

  void run() const override {
    std::vector<Seed> seeds = seeds_.given(all_vertices_, "--seed, --seeds, --random-seeds or --all-vertices");
    const std::optional<Length> radius = parse_length(radius_);
    if (!radius || !(radius->value > 0.0)) throw InputError("--radius must be a positive finite number (or a multiple of h: 5h)");
    ExpMapOptions options;
    options.directions = parse_directions(directions_);
    options.method = parse_enum<Method>(method_).value();
    options.threads = threads_;
    set_step(options.trace, step_, tolerance_);
    const MapFormat format = output_format();
    const Model model = mesh_.load();
    options.radius = radius->length(model.mean_edge_length());
    if (!std::isfinite(options.radius)) throw InputError("--radius must be a positive finite number");
    std::vector<SurfacePoint> starts = seeds_.resolve(model, seeds);
    if (all_vertices_)
      for (std::uint32_t v = 0; v < model.mesh().vertex_count(); ++v)
        if (model.mesh().is_referenced(Vertex{v})) {
          seeds.push_back(vertex_seed(v));
          starts.push_back(vertex_point(model, v));
        }
    if (format == MapFormat::obj) {
      if (starts.size() != 1)
        throw InputError("--format obj writes one seed's map, got " + std::to_string(starts.size()) +
                         " seeds: use --format npy or csv");
      const ExpMap map = compute_expmap(model, starts[0], options);
      write_file_atomically(out_, [&](std::ostream& o) { write_expmap_obj(o, model, map); });
      return summarize(ExpMapCounts{1, map.inside, map.unmapped, map.rays.size()});
    }
    const int rays = options.directions != 0 ? options.directions : auto_directions(model, options.radius);
    ExpMapInfo info{model.path(), {}, options.radius, rays, std::string(enum_name(options.method)),
                    options.trace.step.length(model.mean_edge_length())};
    if (options.method == Method::png1 && options.trace.control == StepControl::automatic)
      info.tolerance = options.trace.tolerance.length(model.mean_edge_length());
    for (const Seed& s : seeds) info.seeds.push_back(s.text);
    if (format == MapFormat::npy) {
      ExpMapNpyWriter writer(out_, std::move(info));  // a bad --out fails before the work
      compute_expmaps(model, starts, options, [&](const SeedExpMap& map) { writer.write(map); });
      writer.finish();
      return summarize(writer.counts());
    }
    ExpMapCounts counts;
    write_file_atomically(out_, [&](std::ostream& o) {
      ExpMapCsvWriter writer(o);
      compute_expmaps(model, starts, options, [&](const SeedExpMap& map) { writer.write(map); });
      counts = writer.counts();
    });
    summarize(counts);
  }

 private:
  MapFormat output_format() const {
    if (format_ == "obj" || (format_.empty() && out_.ends_with(".obj"))) return MapFormat::obj;
    if (format_ == "csv" || (format_.empty() && out_.ends_with(".csv"))) return MapFormat::csv;
    return MapFormat::npy;
  }
  // One line on stderr: what was mapped and what was left out.
  void summarize(const ExpMapCounts& counts) const {
    if (quiet_) return;
    const double seeds = counts.seeds ? double(counts.seeds) : 1.0;
    std::fprintf(stderr,
                 "geotrace expmap: %zu seeds, %.1f rays per seed, %zu vertices mapped (%.1f per seed), %zu unmapped (%.2f "
                 "per seed)\n",
                 counts.seeds, double(counts.rays) / seeds, counts.mapped, double(counts.mapped) / seeds, counts.unmapped,
                 double(counts.unmapped) / seeds);
  }

  MeshArguments mesh_;
  SeedArguments seeds_;
  bool all_vertices_ = false;
  std::string radius_;
  std::string directions_ = "auto";
  std::string step_ = "auto";
  std::string tolerance_ = default_tolerance_text();
  std::string method_ = "png1";
  int threads_ = 0;
  std::string format_, out_;
  bool quiet_ = false;
};

}  // namespace

std::unique_ptr<Command> make_expmap_command() { return std::make_unique<ExpmapCommand>(); }

}  // namespace geotrace::cli
