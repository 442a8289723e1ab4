// Replays the fuzz targets' seed corpora and every input fuzzing found (tests/fuzz/corpus/<target>/,
// tests/fuzz/regressions/<target>/) through the same entry functions, in the normal build.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_entries.h"

namespace fs = std::filesystem;

namespace {

// The files of `folder` (none if it does not exist), sorted for a stable order.
std::vector<fs::path> files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  if (fs::is_directory(folder))
    for (const auto& entry : fs::directory_iterator(folder))
      if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::uint8_t> bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("every fuzz corpus and regression input keeps the readers' and the tracer's contracts") {
  for (const geotrace::fuzz::Target& target : geotrace::fuzz::targets) {
    std::size_t replayed = 0;
    for (const char* kind : {"corpus", "regressions"})
      for (const fs::path& file : files_in(fs::path(GEOTRACE_FUZZ_DIR) / kind / target.name)) {
        INFO(file.string());
        const std::vector<std::uint8_t> bytes = bytes_of(file);
        CHECK_NOTHROW(target.run(bytes));
        ++replayed;
      }
    INFO(std::string(target.name));
    CHECK(replayed > 0);  // every target has a seed corpus
  }
}
