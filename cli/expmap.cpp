// `geotrace expmap`: local polar coordinates around a seed, written as texture coordinates.
#include <cmath>

#include "command.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/atomic_file.h"
#include "geotrace/formats/expmap_obj.h"
#include "geotrace/mesh/errors.h"
#include "options.h"

namespace geotrace::cli {

namespace {

class ExpmapCommand : public Command {
 public:
  CLI::App& add_to(CLI::App& app) override {
    CLI::App* expmap =
        app.add_subcommand("expmap", "Exponential map: local polar coordinates around a seed, as an OBJ with vt");
    mesh_.add_to(*expmap);
    expmap->add_option("--seed", seed_, "Centre: v:IDX, f:FACE:B0,B1,B2, e:V0,V1:T or p:X,Y,Z")->required();
    expmap->add_option("--radius", radius_, "Geodesic radius of the disc")->required();
    expmap->add_option("--directions", directions_, "Radial geodesics")
        ->capture_default_str()
        ->check(CLI::Range(3, 1000000));
    expmap->add_option("--step", step_,
                       "Step: auto (error-controlled, the rays sampled every 0.0625h) or a fixed step, a multiple of h "
                       "(0.0625h) or absolute, which is also the sample spacing")
        ->capture_default_str();
    expmap->add_option("--tolerance", tolerance_, "--step auto: local error bound of a step, a multiple of h or absolute")
        ->capture_default_str();
    expmap->add_option("--method", method_, "png1 or straightest")->capture_default_str()->check(is_name_of<Method>());
    expmap->add_option("--out", out_, "Output OBJ: the mesh with vt = polar coordinates mapped to the plane")->required();
    return *expmap;
  }

  void run() const override {
    const Seed seed = parse_seed(seed_);
    if (!(radius_ > 0.0) || !std::isfinite(radius_)) throw InputError("--radius must be a positive finite number");
    const Model model = mesh_.load();
    const SurfacePoint start = resolve_seed(model, seed);
    ExpMapOptions options;
    options.radius = radius_;
    options.directions = directions_;
    options.method = parse_enum<Method>(method_).value();
    set_step(options.trace, step_, tolerance_);
    const ExpMap map = compute_expmap(model, start, options);
    write_file_atomically(out_, [&](std::ostream& o) { write_expmap_obj(o, model, map); });
  }

 private:
  MeshArguments mesh_;
  std::string seed_;
  double radius_ = 0.0;
  int directions_ = 60;
  std::string step_ = "auto";
  std::string tolerance_ = default_tolerance_text();
  std::string method_ = "png1";
  std::string out_;
};

}  // namespace

std::unique_ptr<Command> make_expmap_command() { return std::make_unique<ExpmapCommand>(); }

}  // namespace geotrace::cli
