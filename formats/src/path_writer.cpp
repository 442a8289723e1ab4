#include "geotrace/formats/path_writer.h"

#include <cmath>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <utility>

#include "geotrace/mesh/errors.h"
#include "json.h"
#include "text_line.h"

namespace geotrace {

OutputFormat parse_output_format(const std::string& name) {
  if (const auto format = parse_enum<OutputFormat>(name)) return *format;
  const std::vector<std::string> names = enum_names<OutputFormat>();
  std::string expected;
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  throw InputError("unknown output format '" + name + "' (expected " + expected + ")");
}

OutputFormat format_from_path(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".csv" || ext == ".CSV") return OutputFormat::csv;
  if (ext == ".obj" || ext == ".OBJ") return OutputFormat::obj;
  return OutputFormat::json;
}

namespace {

// A double as nlohmann::json's dump() writes it, by the function dump() calls (its shortest
// round-trip Grisu2 digits, "0.0" style zeros, null for NaN and infinities): the JSON paths are
// written by hand, without building a json tree per path, in the same bytes: formatting 600
// sphere paths took 0.46 s through a tree, 0.095 s so (bench_batch --output --quick).
constexpr std::size_t kJsonNumberChars = 64;  // the buffer nlohmann's serializer gives it

TextLine& json_number(TextLine& line, double v) {
  if (!std::isfinite(v)) return line << std::string_view("null");
  return line.write(kJsonNumberChars, [v](char* first, char* last) { return nlohmann::detail::to_chars(first, last, v); });
}

TextLine& json_array(TextLine& line, double a, double b, double c) {
  line << '[';
  json_number(line, a) << ',';
  json_number(line, b) << ',';
  return json_number(line, c) << ']';
}

TextLine& json_array(TextLine& line, const Vec3& v) { return json_array(line, v.x, v.y, v.z); }

// OutputInfo::with_tangents asks for a tangent per point: a path traced without
// TraceOptions::tangents has none to write.
void check_tangents(const OutputInfo& info, const GeodesicPath& path) {
  if (info.with_tangents && path.tangents.size() != path.points.size())
    throw std::invalid_argument("PathFormatter: tangents asked for, but a path has " + std::to_string(path.tangents.size()) +
                                " for " + std::to_string(path.points.size()) + " points (TraceOptions::tangents)");
}

// One path as nlohmann's dump() of its object wrote it: no spaces, keys in sorted order (its
// objects are std::maps), so "direction" < "direction_xyz" < "end_normal" < "end_surface_bary" <
// … < "termination",
// and in a point "surface_xyz" < "tangent" < "xyz".
void append_json(std::string& out, const OutputInfo& info, const BatchPosition& at, const BatchJob& job,
                 const GeodesicPath& path) {
  check_tangents(info, path);
  TextLine line;
  line << std::string_view(at.index > 0 ? ",\n" : "\n") << std::string_view("{\"direction\":") << job.direction_index
       << std::string_view(",\"direction_xyz\":");
  json_array(line, job.direction) << std::string_view(",\"end_normal\":");
  json_array(line, path.end_normal) << std::string_view(",\"end_surface_bary\":");
  const SurfacePoint& end = path.end_surface_point;
  json_array(line, end.bary[0], end.bary[1], end.bary[2]) << std::string_view(",\"end_surface_face\":") << end.face.idx()
                                                            << std::string_view(",\"end_tangent\":");
  json_array(line, path.end_tangent) << std::string_view(",\"fallback_steps\":") << path.fallback_steps
                                     << std::string_view(",\"length_mesh\":");
  json_number(line, path.length_mesh) << std::string_view(",\"length_surface\":");
  json_number(line, path.length_surface);
  line.append_to(out);
  if (!path.message.empty()) out += ",\"message\":" + nlohmann::json(path.message).dump();  // escaped by nlohmann
  out += ",\"points\":[";
  for (std::size_t k = 0; k < path.points.size(); ++k) {
    const PathPoint& p = path.points[k];
    line << std::string_view(k > 0 ? ",{\"bary\":" : "{\"bary\":");
    json_array(line, p.point.bary[0], p.point.bary[1], p.point.bary[2]);
    if (p.crossing) line << std::string_view(",\"crossing\":true");
    line << std::string_view(",\"face\":") << p.point.face.idx();
    if (info.with_surface_points) json_array(line << std::string_view(",\"surface_xyz\":"), p.surface_xyz);
    if (info.with_tangents) json_array(line << std::string_view(",\"tangent\":"), path.tangents[k]);
    json_array(line << std::string_view(",\"xyz\":"), p.xyz) << '}';
    line.append_to(out);
  }
  line << std::string_view("],\"seed\":") << job.seed << std::string_view(",\"steps\":") << path.steps
       << std::string_view(",\"termination\":\"") << std::string_view(to_string(path.termination)) << std::string_view("\"}");
  line.append_to(out);
}

// One row per point: path, seed, direction, point, face, barycentrics, xyz (, surface xyz),
// termination (, tangent).
void append_csv(std::string& out, const OutputInfo& info, const BatchPosition& at, const BatchJob& job,
                const GeodesicPath& path) {
  check_tangents(info, path);
  const std::string_view termination = to_string(path.termination);
  TextLine line;
  for (std::size_t k = 0; k < path.points.size(); ++k) {
    const PathPoint& p = path.points[k];
    line << at.index << ',' << job.seed << ',' << job.direction_index << ',' << k << ',' << p.point.face.idx() << ','
         << p.point.bary[0] << ',' << p.point.bary[1] << ',' << p.point.bary[2] << ',' << p.xyz.x << ',' << p.xyz.y << ','
         << p.xyz.z;
    if (info.with_surface_points) line << ',' << p.surface_xyz.x << ',' << p.surface_xyz.y << ',' << p.surface_xyz.z;
    line << ',' << termination;
    if (info.with_tangents) {
      const Vec3& t = path.tangents[k];
      line << ',' << t.x << ',' << t.y << ',' << t.z;
    }
    line << '\n';
    line.append_to(out);
  }
}

// Its vertices (v), then one polyline (l) through them, numbered from 1 across the whole file:
// the path's first vertex is the batch's point at.first_point.
void append_obj(std::string& out, const BatchPosition& at, const GeodesicPath& path) {
  append_obj_vertices(out, path);
  append_obj_polyline(out, at.first_point, path.points.size());
}

}  // namespace

void append_obj_vertices(std::string& out, const GeodesicPath& path) {
  TextLine line;
  for (const PathPoint& p : path.points) {
    line << "v " << p.xyz.x << ' ' << p.xyz.y << ' ' << p.xyz.z << '\n';
    line.append_to(out);
  }
}

void append_obj_polyline(std::string& out, std::size_t first_point, std::size_t points) {
  if (points < 2) return;
  TextLine line;
  out += 'l';
  for (std::size_t k = 0; k < points; ++k) {
    line << ' ' << first_point + 1 + k;
    line.append_to(out);
  }
  out += '\n';
}

PathFormatter::PathFormatter(OutputFormat format, OutputInfo info) : format_(format), info_(std::move(info)) {
  if (format_ == OutputFormat::npy) throw std::invalid_argument("PathFormatter: npy is a folder of arrays (NpyWriter)");
}

std::string PathFormatter::head() const {
  switch (format_) {
    case OutputFormat::json: {
      nlohmann::json fields{{"mesh", info_.mesh}, {"method", info_.method}, {"length", nullptr}, {"step", info_.step}};
      if (info_.length) fields["length"] = *info_.length;
      if (info_.tolerance > 0.0) fields["step"] = "auto", fields["tolerance"] = info_.tolerance;
      std::string head = fields.dump();
      head.pop_back();  // reopen the object to append the streamed "paths" array
      return head + ",\"paths\":[";
    }
    case OutputFormat::csv:
      return std::string("path,seed,direction,point,face,b0,b1,b2,x,y,z") + (info_.with_surface_points ? ",sx,sy,sz" : "") +
             ",termination" + (info_.with_tangents ? ",tx,ty,tz" : "") + "\n";
    case OutputFormat::obj:
      return "# geotrace " + info_.method + " geodesics on " + info_.mesh + ": one polyline (l) per path\n";
    case OutputFormat::npy:
      break;
  }
  return {};
}

void PathFormatter::append(std::string& out, const BatchPosition& at, const BatchJob& job, const GeodesicPath& path) const {
  switch (format_) {
    case OutputFormat::json:
      append_json(out, info_, at, job, path);
      break;
    case OutputFormat::csv:
      append_csv(out, info_, at, job, path);
      break;
    case OutputFormat::obj:
      append_obj(out, at, path);
      break;
    case OutputFormat::npy:
      break;
  }
}

std::string PathFormatter::tail() const { return format_ == OutputFormat::json ? "\n]}\n" : ""; }

std::string SummaryFormatter::head() {
  return "seed,direction,termination,length_mesh,length_surface,steps,end_face,end_b0,end_b1,end_b2,end_x,end_y,end_z,"
         "message,end_tx,end_ty,end_tz,end_nx,end_ny,end_nz,end_surface_face,end_surface_b0,end_surface_b1,"
         "end_surface_b2\n";
}

void SummaryFormatter::append(std::string& out, const BatchJob& job, const GeodesicPath& path) {
  const PathPoint& e = path.points.back();
  TextLine line;
  line << job.seed << ',' << job.direction_index << ',' << std::string_view(to_string(path.termination)) << ','
       << path.length_mesh << ',' << path.length_surface << ',' << path.steps << ',' << e.point.face.idx() << ','
       << e.point.bary[0] << ',' << e.point.bary[1] << ',' << e.point.bary[2] << ',' << e.xyz.x << ',' << e.xyz.y << ','
       << e.xyz.z << ',';
  line.append_to(out);
  const std::size_t message = out.size();
  out += path.message;  // unbounded, so not part of the line
  for (std::size_t i = message; i < out.size(); ++i)
    if (out[i] == ',' || out[i] == '\n') out[i] = ';';
  const Vec3 &t = path.end_tangent, &n = path.end_normal;
  const SurfacePoint& end = path.end_surface_point;
  line << ',' << t.x << ',' << t.y << ',' << t.z << ',' << n.x << ',' << n.y << ',' << n.z << ',' << end.face.idx() << ','
       << end.bary[0] << ',' << end.bary[1] << ',' << end.bary[2] << '\n';
  line.append_to(out);
}

PathWriter::PathWriter(std::ostream& out, OutputFormat format, OutputInfo info)
    : out_(out), formatter_(format, std::move(info)) {
  out_ << formatter_.head();
}

void PathWriter::write(const TracedPath& t) {
  text_.clear();
  formatter_.append(text_, next_, BatchJob{{}, t.start_direction, t.seed, t.direction}, t.path);
  out_ << text_;
  ++next_.index;
  next_.first_point += t.path.points.size();
}

void PathWriter::finish() { out_ << formatter_.tail(); }

SummaryWriter::SummaryWriter(std::ostream& out) : out_(out) { out_ << SummaryFormatter::head(); }

void SummaryWriter::write(const TracedPath& t) {
  text_.clear();
  SummaryFormatter::append(text_, BatchJob{{}, t.start_direction, t.seed, t.direction}, t.path);
  out_ << text_;
}

void write_paths(std::ostream& out, OutputFormat format, const OutputInfo& info, const std::vector<TracedPath>& paths) {
  PathWriter writer(out, format, info);
  for (const TracedPath& t : paths) writer.write(t);
  writer.finish();
}

}  // namespace geotrace
