#include "seeds.h"

#include <filesystem>
#include <fstream>

#include "geotrace/engine/directions.h"
#include "geotrace/mesh/errors.h"

namespace geotrace::cli {

void for_each_line(const std::string& path, const std::string& kind,
                   const std::function<void(const std::string&, std::size_t)>& line) {
  if (std::filesystem::is_directory(path)) throw InputError(path + ": is a directory, not a " + kind + " file");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the " + kind + " file");
  std::size_t count = 0;
  std::string text;
  for (std::size_t n = 1; std::getline(in, text); ++n) {
    text = text.substr(0, text.find('#'));
    const std::size_t b = text.find_first_not_of(" \t\r"), e = text.find_last_not_of(" \t\r");
    if (b == std::string::npos) continue;
    try {
      line(text.substr(b, e - b + 1), count++);
    } catch (const InputError& err) {
      throw InputError(path + ": line " + std::to_string(n) + ": " + err.what());
    }
  }
  if (count == 0) throw InputError(path + ": no " + kind + " in the file");
}

Seed vertex_seed(std::uint32_t v) {
  return Seed{.kind = Seed::Kind::vertex, .text = "v:" + std::to_string(v), .ids = {std::int64_t(v), 0}};
}

void SeedArguments::add_to(CLI::App& app) {
  app.add_option("--seed", seeds, "Start point: v:IDX, f:FACE:B0,B1,B2, e:V0,V1:T or p:X,Y,Z (repeatable)");
  app.add_option("--seeds", file, "File of seeds, one per line ('#' comments)");
  app.add_option("--random-seeds", random, "K distinct random vertices as seeds");
  app.add_option("--rng-seed", rng_seed, "Random generator seed for --random-seeds")->capture_default_str();
}

std::vector<Seed> SeedArguments::given(bool others, const std::string& flags) const {
  std::vector<Seed> out;
  for (const std::string& s : seeds) out.push_back(parse_seed(s));
  if (!file.empty())
    for_each_line(file, "seeds", [&](const std::string& text, std::size_t) { out.push_back(parse_seed(text)); });
  if (out.empty() && random == 0 && !others) throw InputError("give seeds with " + flags);
  return out;
}

std::vector<SurfacePoint> SeedArguments::resolve(const Model& model, std::vector<Seed>& given) const {
  for (const std::uint32_t v : random_vertices(model.mesh(), random, rng_seed)) given.push_back(vertex_seed(v));
  std::vector<SurfacePoint> starts;
  starts.reserve(given.size());
  for (const Seed& seed : given) starts.push_back(resolve_seed(model, seed));
  return starts;
}

}  // namespace geotrace::cli
