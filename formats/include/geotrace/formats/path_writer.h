// Writing traced paths as they come: JSON, CSV or OBJ, and a CSV summary with one row per path;
// the npy folder is npy_writer.h.
#pragma once

#include <array>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/names.h"
#include "geotrace/engine/path.h"

namespace geotrace {

enum class OutputFormat { json, csv, obj, npy };

template <>
struct EnumTable<OutputFormat> {
  static constexpr std::array<EnumName<OutputFormat>, 4> entries{{{OutputFormat::json, "json"},
                                                                  {OutputFormat::csv, "csv"},
                                                                  {OutputFormat::obj, "obj"},
                                                                  {OutputFormat::npy, "npy"}}};
};

// "json", "csv", "obj" or "npy"; throws InputError otherwise.
OutputFormat parse_output_format(const std::string& name);
// The format named by a file's extension (.json, .csv, .obj), json when it names none. npy, a
// folder, is never inferred: it is asked for by name.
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
  // The arc length of every path; nullopt when the paths have lengths of their own and no common
  // one (geotrace trace --jobs, every line with its LENGTH): written null.
  std::optional<double> length = 0.0;
  double step = 0.0;
  bool with_surface_points = true;  // false for flat methods: surface_xyz is left out
  double tolerance = 0.0;           // > 0: automatic steps at this tolerance ("step" is then written "auto")
  // The paths carry a tangent per point (TraceOptions::tangents): JSON's "tangent" per point,
  // CSV's tx,ty,tz columns, npy's tangents.npy. The end tangent and normal are always written.
  bool with_tangents = false;
};

// The text of a paths document, one path at a time and each independently of the others (its
// place in the document is all in BatchPosition), so that many threads may format paths at once
// (BatchOutput::format): the document is head(), every path's text in path order, then tail().
class PathFormatter {
 public:
  PathFormatter(OutputFormat format, OutputInfo info);  // json, csv or obj
  std::string head() const;
  void append(std::string& out, const BatchPosition& at, const BatchJob& job, const GeodesicPath& path) const;
  std::string tail() const;

 private:
  OutputFormat format_;
  OutputInfo info_;
};

// A path's OBJ text in its two halves, for a writer that learns where the path's points start
// only after they are formatted (geotrace trace under MPI): its vertices (v lines), then its
// polyline (l), numbered from 1 across the file, its first vertex the batch's point first_point;
// none for fewer than two points. PathFormatter's OBJ text of a path is the two in a row.
void append_obj_vertices(std::string& out, const GeodesicPath& path);
void append_obj_polyline(std::string& out, std::size_t first_point, std::size_t points);

// The summary CSV (one row per path: where it started, how it ended, its lengths, end point,
// message, then its end tangent and end normal), formatted like PathFormatter.
struct SummaryFormatter {
  static std::string head();
  static void append(std::string& out, const BatchJob& job, const GeodesicPath& path);
};

// Writes paths one at a time as they come (a batch never needs to hold them all).
class PathWriter {
 public:
  PathWriter(std::ostream& out, OutputFormat format, OutputInfo info);  // json, csv or obj
  void write(const TracedPath& path);
  void finish();  // closes the document (JSON's closing brackets); call once, after the last path

 private:
  std::ostream& out_;
  PathFormatter formatter_;
  BatchPosition next_;
  std::string text_;
};

// One CSV row per path: where it started, how it ended, its lengths, end point and end frame.
class SummaryWriter {
 public:
  explicit SummaryWriter(std::ostream& out);
  void write(const TracedPath& path);

 private:
  std::ostream& out_;
  std::string text_;
};

void write_paths(std::ostream& out, OutputFormat format, const OutputInfo& info, const std::vector<TracedPath>& paths);

}  // namespace geotrace
