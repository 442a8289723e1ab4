#include "geotrace/formats/npy_writer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "geotrace/mesh/errors.h"
#include "json.h"
#include "little_endian.h"
#include "npy_folder.h"

namespace geotrace {

namespace {

namespace fs = std::filesystem;

// meta.json's "format": what marks a folder as an npy output that a later run may replace.
constexpr const char* kFormatName = "geotrace npy";
constexpr int kFormatVersion = 1;
// Every header is reserved at this size (a multiple of 64, as NPY 1.0 wants) and rewritten with
// the final shape at the end: the longest, a 20-digit row count with 3 columns, takes 89 bytes.
constexpr std::size_t kHeaderBytes = 128;

enum class Rows { point, path, path_plus_one };

struct ArraySpec {
  const char* name;
  const char* descr;  // numpy's type string: byte order, kind, item size
  std::size_t item_bytes, columns;
  Rows rows;
  const char* meaning;
};

// The files of the folder, in the order of `Slot` (the byte buffers of a chunk).
enum Slot : std::size_t {
  points, surface_points, faces, bary, crossing, offsets, seed, direction, direction_xyz, termination,
  length_mesh, length_surface, steps, fallback_steps, end_tangent, end_normal, end_surface_face, end_surface_bary, tangents,
  messages, slot_count
};

constexpr std::array<ArraySpec, messages> kArrays{{
    {"points", "<f8", 8, 3, Rows::point, "the point on the mesh M"},
    {"surface_points", "<f8", 8, 3, Rows::point, "the point on the smooth surface M-hat (png1 only)"},
    {"faces", "<u4", 4, 1, Rows::point, "the face of the point"},
    {"bary", "<f8", 8, 3, Rows::point, "its barycentric coordinates in that face"},
    {"crossing", "|b1", 1, 1, Rows::point, "an inserted edge or vertex crossing, not a step of the method"},
    {"offsets", "<i8", 8, 1, Rows::path_plus_one, "path i's points are rows offsets[i]:offsets[i+1]"},
    {"seed", "<i8", 8, 1, Rows::path, "index of the path's seed"},
    {"direction", "<i8", 8, 1, Rows::path, "index of its direction for that seed"},
    {"direction_xyz", "<f8", 8, 3, Rows::path, "the unit tangent it started with"},
    {"termination", "|u1", 1, 1, Rows::path, "how it ended: termination_codes"},
    {"length_mesh", "<f8", 8, 1, Rows::path, "length of the polyline on M"},
    {"length_surface", "<f8", 8, 1, Rows::path, "arc length travelled on M-hat"},
    {"steps", "<i8", 8, 1, Rows::path, "integration steps (png1) or faces crossed (straightest)"},
    {"fallback_steps", "<i8", 8, 1, Rows::path, "png1 steps taken as a walk along the tangent"},
    {"end_tangent", "<f8", 8, 3, Rows::path, "the unit tangent at its last point"},
    {"end_normal", "<f8", 8, 3, Rows::path, "the unit surface normal there, carried continuously from the start"},
    {"end_surface_face", "<u4", 4, 1, Rows::path, "the end as a start point: its face (png1: of the M-hat point)"},
    {"end_surface_bary", "<f8", 8, 3, Rows::path, "the end as a start point: its barycentrics in that face"},
    {"tangents", "<f8", 8, 3, Rows::point, "the unit tangent at the point (--tangents only)"},
}};
constexpr const char* kMessagesFile = "messages.jsonl";

bool is_npy_output(const fs::path& folder) { return has_meta_format(folder, kFormatName); }

}  // namespace

struct NpyWriter::File {
  fs::path path;
  std::ofstream out;
};

std::vector<NpyArrayInfo> npy_arrays() {
  std::vector<NpyArrayInfo> arrays;
  for (const ArraySpec& a : kArrays)
    arrays.push_back({a.name, a.descr, a.rows == Rows::point ? "point" : a.rows == Rows::path ? "path" : "path+1",
                      a.meaning});
  return arrays;
}

std::string npy_header(const std::string& descr, const std::vector<std::size_t>& shape, std::size_t size) {
  std::string dims;  // "N," for one dimension (a Python tuple), else "N, 3"
  for (std::size_t i = 0; i < shape.size(); ++i) dims += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ',';
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const std::string magic("\x93NUMPY\x01\x00", 8);
  const std::size_t fixed = magic.size() + 2 + dict.size() + 1;  // + header length + '\n'
  if (fixed > size || size % 64 != 0 || size - magic.size() - 2 > UINT16_MAX)
    throw std::length_error("npy_header: the header does not fit " + std::to_string(size) + " bytes");
  dict.append(size - fixed, ' ');
  dict += '\n';
  std::string header = magic;
  put(header, std::uint16_t(size - magic.size() - 2));
  return header + dict;
}

std::size_t NpyFormatter::buffers() { return slot_count; }

void NpyFormatter::format(std::span<std::string> bytes, const BatchPosition& at, const BatchJob& job,
                          const GeodesicPath& path) const {
  if (with_tangents_ && path.tangents.size() != path.points.size())
    throw std::invalid_argument("NpyFormatter: tangents asked for, but a path has " + std::to_string(path.tangents.size()) +
                                " for " + std::to_string(path.points.size()) + " points (TraceOptions::tangents)");
  for (const PathPoint& p : path.points) {
    put(bytes[points], p.xyz);
    if (with_surface_points_) put(bytes[surface_points], p.surface_xyz);
    put(bytes[faces], p.point.face.idx());
    for (double b : p.point.bary) put(bytes[bary], b);
    put(bytes[crossing], std::uint8_t(p.crossing));
  }
  put(bytes[offsets], std::int64_t(at.first_point));
  put(bytes[seed], std::int64_t(job.seed));
  put(bytes[direction], std::int64_t(job.direction_index));
  put(bytes[direction_xyz], job.direction);
  put(bytes[termination], std::uint8_t(path.termination));
  put(bytes[length_mesh], path.length_mesh);
  put(bytes[length_surface], path.length_surface);
  put(bytes[steps], std::int64_t(path.steps));
  put(bytes[fallback_steps], std::int64_t(path.fallback_steps));
  put(bytes[end_tangent], path.end_tangent);
  put(bytes[end_normal], path.end_normal);
  put(bytes[end_surface_face], path.end_surface_point.face.idx());
  for (const double b : path.end_surface_point.bary) put(bytes[end_surface_bary], b);
  if (with_tangents_)
    for (const Vec3& t : path.tangents) put(bytes[tangents], t);
  if (!path.message.empty()) bytes[messages] += nlohmann::json{{"path", at.index}, {"message", path.message}}.dump() + "\n";
}

void NpyFormatter::shift_offsets(std::span<std::string> bytes, std::size_t shift) {
  std::string& column = bytes[offsets];
  std::string value;  // one little-endian int64, as put() writes it
  for (std::size_t at = 0; at + sizeof(std::int64_t) <= column.size(); at += sizeof(std::int64_t)) {
    std::array<char, sizeof(std::int64_t)> b;
    std::memcpy(b.data(), column.data() + at, b.size());
    if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
    std::int64_t v;
    std::memcpy(&v, b.data(), b.size());
    value.clear();
    put(value, std::int64_t(v + std::int64_t(shift)));
    std::memcpy(column.data() + at, value.data(), value.size());
  }
}

NpyWriter::NpyWriter(const std::string& folder, OutputInfo info)
    : info_(std::move(info)), formatter_(info_.with_surface_points, info_.with_tangents),
      folder_(folder, is_npy_output) {
  files_.resize(slot_count);
  const std::vector<FileSlot> slots = file_slots(folder_.temp(), info_);
  for (std::size_t s = 0; s < slot_count; ++s) {
    if (slots[s].path.empty()) continue;
    const fs::path& path = slots[s].path;
    files_[s] = std::make_unique<File>(File{path, std::ofstream(path, std::ios::binary | std::ios::trunc)});
    if (s != messages) files_[s]->out << std::string(kHeaderBytes, ' ');  // rewritten by finish()
    if (!files_[s]->out) throw InputError(folder + ": cannot write " + path.filename().string());
  }
}

NpyWriter::~NpyWriter() = default;

std::size_t NpyWriter::buffers() const { return NpyFormatter::buffers(); }

void NpyWriter::format(std::span<std::string> bytes, const BatchPosition& at, const BatchJob& job,
                       const GeodesicPath& path) const {
  formatter_.format(bytes, at, job, path);
}

void NpyWriter::write(std::span<const std::string> bytes) {
  for (std::size_t s = 0; s < slot_count; ++s)
    if (files_[s]) files_[s]->out.write(bytes[s].data(), std::streamsize(bytes[s].size()));
  paths_ += bytes[termination].size();  // one byte per path
  points_ += bytes[crossing].size();    // one byte per point
  for (const auto& f : files_)
    if (f && !f->out) throw InputError(folder_.path() + ": write failed");
}

std::string NpyWriter::meta() const {
  nlohmann::json codes = nlohmann::json::object();
  for (const EnumName<Termination>& e : EnumTable<Termination>::entries) codes[std::string(e.name)] = int(e.value);
  nlohmann::json arrays = nlohmann::json::object();
  for (std::size_t s = 0; s < kArrays.size(); ++s)
    if (files_[s])
      arrays[kArrays[s].name] = {{"dtype", kArrays[s].descr}, {"shape", shape(s)}, {"meaning", kArrays[s].meaning}};
  nlohmann::json meta = {{"format", kFormatName},
          {"version", kFormatVersion},
          {"mesh", info_.mesh},
          {"method", info_.method},
          {"length", info_.length ? nlohmann::json(*info_.length) : nlohmann::json(nullptr)},
          {"step", info_.step},
          {"paths", paths_},
          {"points", points_},
          {"termination_codes", codes},
          {"arrays", arrays},
          {"messages", std::string(kMessagesFile) + ": one {\"path\": i, \"message\": text} line per path with a message"}};
  if (info_.tolerance > 0.0) meta["step"] = "auto", meta["tolerance"] = info_.tolerance;
  return meta.dump(2) + "\n";
}

std::vector<std::size_t> NpyWriter::shape(std::size_t slot) const {
  const ArraySpec& a = kArrays[slot];
  const std::size_t rows = a.rows == Rows::point ? points_ : a.rows == Rows::path ? paths_ : paths_ + 1;
  return a.columns == 1 ? std::vector<std::size_t>{rows} : std::vector<std::size_t>{rows, a.columns};
}

std::vector<NpyWriter::FileSlot> NpyWriter::file_slots(const fs::path& folder, const OutputInfo& info) {
  std::vector<FileSlot> slots(slot_count);
  for (std::size_t s = 0; s < slot_count; ++s) {
    if ((s == surface_points && !info.with_surface_points) || (s == tangents && !info.with_tangents)) continue;
    const std::string name = s == messages ? std::string(kMessagesFile) : std::string(kArrays[s].name) + ".npy";
    slots[s] = {folder / name, s == messages ? 0 : kHeaderBytes};
  }
  return slots;
}

void NpyWriter::finish_written(std::size_t paths, std::size_t points) {
  paths_ = paths;
  points_ = points;
  files_[offsets]->out.seekp(std::streamoff(kHeaderBytes + paths * sizeof(std::int64_t)));
  finish();
}

void NpyWriter::finish() {
  std::string end;
  put(end, std::int64_t(points_));  // offsets[P]: one past the last point
  files_[offsets]->out.write(end.data(), std::streamsize(end.size()));
  for (std::size_t s = 0; s < slot_count; ++s) {
    if (!files_[s]) continue;
    std::ofstream& out = files_[s]->out;
    if (s != messages) out.seekp(0) << npy_header(kArrays[s].descr, shape(s), kHeaderBytes);
    out.close();
    if (!out) throw InputError(folder_.path() + ": write failed");
  }
  commit_npy_folder(folder_, meta());
}

}  // namespace geotrace
