// `geotrace render`: the mesh, and paths files drawn on it, as a PNG.
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "command.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/paths_reader.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/render/render.h"
#include "options.h"

namespace geotrace::cli {

namespace {

// --path-style's values.
constexpr const char* kSolid = "solid";
constexpr const char* kDashed = "dashed";

class RenderCommand : public Command {
 public:
  CLI::App& add_to(CLI::App& app) override {
    CLI::App* render = app.add_subcommand("render", "Picture of the mesh with traced paths on it, as PNG");
    mesh_.add_to(*render);
    render->add_option("--paths", paths_, "JSON paths file from geotrace trace (repeatable)");
    render->add_option("--out", out_, "Output image (.png)")->required();
    render->add_option("--width", width_, "Image width in pixels")->capture_default_str();
    render->add_option("--height", height_, "Image height in pixels")->capture_default_str();
    add_camera_options(*render);
    render->add_flag("--wireframe", wireframe_, "Draw the mesh edges");
    render->add_option("--samples", samples_, "Samples per pixel, a square number (k x k grid)")->capture_default_str();
    render->add_option("--threads", threads_, "Threads (default: all cores)")->check(CLI::Range(1, 65536));
    add_colour_options(*render);
    add_checker_options(*render);
    return *render;
  }

  // A per-file list whose length is neither 1 nor the number of --paths files.
  std::string usage_problem() const override {
    const std::size_t files = std::max<std::size_t>(1, paths_.size());
    for (const auto& [name, list] : {std::pair{"--tube-radius", &tube_radius_}, std::pair{"--path-color", &path_color_},
                                     std::pair{"--path-style", &path_style_}})
      if (list->size() > 1 && list->size() != files)
        return std::string(name) + " is given " + std::to_string(list->size()) +
               " times: give it once, or once per --paths file (" + std::to_string(files) + ")";
    return {};
  }

  void run() const override {
    RenderOptions o = options();
    std::optional<Seed> checker_seed;
    if (!checkerboard_.empty()) {
      checker_seed = parse_seed(checkerboard_);
      if (!(radius_ > 0.0) || !std::isfinite(radius_)) throw InputError("--radius must be a positive finite number");
      if (checker_size_ && !(*checker_size_ > 0.0 && std::isfinite(*checker_size_)))
        throw InputError("--checker-size must be a positive finite number");
    }
    validate_render_options(o);
    check_image_path(out_);

    const Model model = mesh_.load();
    resolve_camera(model.mesh(), o);  // --up parallel to the view: an error before the paths are read
    std::vector<RenderPath> paths;
    for (std::size_t k = 0; k < paths_.size(); ++k)
      for (RenderPath& p : read_paths_json(paths_[k], model.mesh(), k)) paths.push_back(std::move(p));
    if (checker_seed) o.checkerboard = checkerboard(model, *checker_seed);
    write_png(out_, render(model, paths, o));
  }

  std::string flag(const std::string& option) const override { return render_flag(option, "--"); }

 private:
  void add_camera_options(CLI::App& render);
  void add_colour_options(CLI::App& render);
  void add_checker_options(CLI::App& render);
  RenderOptions options() const;
  Checkerboard checkerboard(const Model& model, const Seed& seed) const;

  MeshArguments mesh_;
  std::vector<std::string> paths_;
  std::string out_;
  int width_ = 1200, height_ = 800, samples_ = 4, threads_ = 0;
  std::string camera_ = "auto", eye_, target_, view_, up_ = "0,1,0";
  double fov_ = 30.0;
  bool wireframe_ = false;
  std::string color_by_;  // default: file with several --paths, else direction
  std::vector<std::string> tube_radius_, path_color_, path_style_;  // none, one for all files, or one per file
  std::string background_ = "ffffff", mesh_color_ = "d6d2ca";
  std::string checkerboard_, checker_step_ = "0.0625h";
  double radius_ = 0.0;
  std::optional<double> checker_size_;  // default radius / 8
  int checker_directions_ = 120;
};

void RenderCommand::add_camera_options(CLI::App& render) {
  CLI::Option* eye = render.add_option("--eye", eye_, "Camera position X,Y,Z (default: automatic)");
  CLI::Option* target = render.add_option("--target", target_, "Point looked at X,Y,Z (default: the mesh's centre)");
  render.add_option("--view", view_, "Automatic camera looking from direction X,Y,Z (default: a 3/4 view)")->excludes(eye);
  render.add_option("--camera", camera_, "auto: frame the whole mesh in a 3/4 view")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto"}))
      ->excludes(eye)
      ->excludes(target);
  render.add_option("--up", up_, "Up direction X,Y,Z")->capture_default_str();
  render.add_option("--fov", fov_, "Vertical field of view in degrees")->capture_default_str();
}

void RenderCommand::add_colour_options(CLI::App& render) {
  render.add_option("--color-by", color_by_,
                    "Path colours: a hue per direction or seed, or one per file (default: file with several --paths)")
      ->check(is_name_of<ColorBy>());
  render.add_option("--tube-radius", tube_radius_,
                    "Path radius: absolute, a multiple of h (0.2h) or pixels (1.5px, the default); once or per file");
  render.add_option("--path-color", path_color_, "Colour RRGGBB of all paths, or auto (by --color-by); once or per file");
  render.add_option("--path-style", path_style_, "solid or dashed; once or per file")
      ->check(CLI::IsMember({kSolid, kDashed}));
  render.add_option("--background", background_, "Background colour RRGGBB")->capture_default_str();
  render.add_option("--mesh-color", mesh_color_, "Mesh colour RRGGBB")->capture_default_str();
}

void RenderCommand::add_checker_options(CLI::App& render) {
  CLI::Option* checkerboard = render.add_option(
      "--checkerboard", checkerboard_, "Colour the mesh with checks in the exponential map around this seed");
  render.add_option("--radius", radius_, "--checkerboard: geodesic radius of the map")->needs(checkerboard);
  checkerboard->needs(render.get_option("--radius"));
  render.add_option("--checker-size", checker_size_, "--checkerboard: side of a check (default: radius / 8)")
      ->needs(checkerboard);
  render.add_option("--checker-directions", checker_directions_, "--checkerboard: radial geodesics")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000000))
      ->needs(checkerboard);
  render.add_option("--checker-step", checker_step_, "--checkerboard: step, a multiple of h or absolute")
      ->capture_default_str()
      ->needs(checkerboard);
}

RenderOptions RenderCommand::options() const {
  RenderOptions o;
  o.width = width_;
  o.height = height_;
  o.samples = samples_;
  o.threads = threads_;
  o.wireframe = wireframe_;
  if (!eye_.empty()) o.eye = parse_vector(eye_, "--eye");
  if (!target_.empty()) o.target = parse_vector(target_, "--target");
  if (!view_.empty()) o.view = parse_vector(view_, "--view");
  o.up = parse_vector(up_, "--up");
  o.fov_degrees = fov_;
  o.background = parse_color(background_);
  o.mesh_color = parse_color(mesh_color_);
  const std::size_t files = std::max<std::size_t>(1, paths_.size());
  o.color_by = color_by_.empty() ? (files > 1 ? ColorBy::group : ColorBy::direction) : parse_enum<ColorBy>(color_by_).value();
  auto per_file = [](const std::vector<std::string>& list, std::size_t k) -> const std::string* {
    return list.empty() ? nullptr : &list[list.size() == 1 ? 0 : k];
  };
  for (std::size_t k = 0; k < files; ++k) {
    PathStyle style;
    if (const std::string* r = per_file(tube_radius_, k)) style.radius = parse_tube_radius(*r);
    if (const std::string* c = per_file(path_color_, k); c && *c != "auto") style.color = parse_color(*c);
    if (const std::string* s = per_file(path_style_, k)) style.dashed = *s == kDashed;
    o.groups.push_back(style);
  }
  return o;
}

Checkerboard RenderCommand::checkerboard(const Model& model, const Seed& seed) const {
  ExpMapOptions expmap;
  expmap.radius = radius_;
  expmap.directions = checker_directions_;
  set_step(expmap.trace, checker_step_, default_tolerance_text());
  ExpMap map = compute_expmap(model, resolve_seed(model, seed), expmap);
  return Checkerboard{std::move(map.uv), checker_size_.value_or(radius_ / 8.0)};
}

}  // namespace

std::unique_ptr<Command> make_render_command() { return std::make_unique<RenderCommand>(); }

}  // namespace geotrace::cli
