// The seed options `trace` and `expmap` share (--seed, --seeds, --random-seeds, --rng-seed), and
// the line reader of their seed and job files.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/engine/seed.h"

namespace geotrace::cli {

// Calls `line` with every line of the text file `path` that is not blank or a comment ('#' to the
// end of the line), trimmed, and the number of lines passed so far; an InputError it throws is
// rethrown naming the file and line. `kind` names the file's contents in messages ("seeds").
void for_each_line(const std::string& path, const std::string& kind,
                   const std::function<void(const std::string&, std::size_t)>& line);

// The seed of a vertex, written "v:ID" in messages as a user would write it.
Seed vertex_seed(std::uint32_t v);

struct SeedArguments {
  std::vector<std::string> seeds;  // --seed
  std::string file;                // --seeds
  std::size_t random = 0;          // --random-seeds
  std::uint64_t rng_seed = 1;      // --rng-seed

  void add_to(CLI::App& app);
  // The seeds written out (--seed, then the file's), parsed; the random ones come with the mesh
  // (resolve). Throws InputError when there are none and `others` (e.g. --all-vertices) is false,
  // the message listing `flags`, the ways to give seeds.
  std::vector<Seed> given(bool others, const std::string& flags = "--seed, --seeds or --random-seeds") const;
  // `given` with the random vertices appended (as v:ID seeds), all on the mesh.
  std::vector<SurfacePoint> resolve(const Model& model, std::vector<Seed>& given) const;
};

}  // namespace geotrace::cli
