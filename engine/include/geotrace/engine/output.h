// Writing traced paths: JSON, CSV and OBJ, and the all-or-nothing file write every output uses.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "geotrace/engine/path.h"

namespace geotrace {

enum class OutputFormat { json, csv, obj };

// "json", "csv" or "obj"; throws InputError otherwise.
OutputFormat parse_output_format(const std::string& name);
// The format named by a file's extension (.json, .csv, .obj), json when it names none.
OutputFormat format_from_path(const std::string& path);

// One traced path with where it came from.
struct TracedPath {
  std::size_t seed = 0;       // index of the seed, in command-line order
  std::size_t direction = 0;  // index of the direction for that seed
  Vec3 start_direction;       // the unit tangent it started with
  GeodesicPath path;
};

struct OutputInfo {
  std::string mesh, method;
  double length = 0.0, step = 0.0;
  bool with_surface_points = true;  // false for flat methods: surface_xyz is left out
};

void write_paths(std::ostream& out, OutputFormat format, const OutputInfo& info, const std::vector<TracedPath>& paths);

// Writes a file through `write` into a temporary file beside it, renamed over `path` only when
// everything was written: a failure never leaves a half-written file. Throws InputError naming
// the path when it cannot be written.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace geotrace
