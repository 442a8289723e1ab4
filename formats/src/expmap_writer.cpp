#include "geotrace/formats/expmap_writer.h"

#include <array>
#include <fstream>
#include <ostream>

#include "geotrace/formats/npy_writer.h"
#include "geotrace/mesh/errors.h"
#include "json.h"
#include "little_endian.h"
#include "npy_folder.h"
#include "text_line.h"

namespace geotrace {

namespace {

namespace fs = std::filesystem;

// meta.json's "format": what marks a folder as an expmap npy output that a later run may replace.
constexpr const char* kFormatName = "geotrace expmap npy";
constexpr int kFormatVersion = 1;
constexpr std::size_t kHeaderBytes = 128;  // reserved, rewritten with the final shape (npy_writer.cpp)

enum Slot : std::size_t { offsets, vertex, uv, frame, unmapped, ray_count, slot_count };

struct ArraySpec {
  const char* name;
  const char* descr;
  const char* meaning;
};

constexpr std::array<ArraySpec, slot_count> kArrays{{
    {"offsets", "<i8", "seed i's vertices are rows offsets[i]:offsets[i+1] of vertex and uv"},
    {"vertex", "<u4", "the vertex, ascending within a seed"},
    {"uv", "<f8", "rho (cos theta, sin theta): the vertex's geodesic polar coordinates about the seed"},
    {"frame", "<f8", "seed i's e_u, e_v and unit normal in 3D (rows): uv (u, v) is the direction u e_u + v e_v"},
    {"unmapped", "<i8", "vertices certainly within the radius that got no uv (rays crossing, a boundary in the way)"},
    {"ray_count", "<i8", "rays traced from the seed"},
}};

constexpr const char* kTheta =
    "theta is measured counter-clockwise about the seed's M-hat normal (frame[i][2]) from e_u = frame[i][0], the "
    "direction at angle 0 (geotrace trace --angle 0: at a vertex its first outgoing edge projected, else the seed "
    "face's first edge); e_v = frame[i][1] is the direction at 90 degrees; uv = rho (cos theta, sin theta)";

bool is_expmap_output(const fs::path& folder) { return has_meta_format(folder, kFormatName); }

}  // namespace

struct ExpMapNpyWriter::File {
  fs::path path;
  std::ofstream out;
};

ExpMapNpyWriter::ExpMapNpyWriter(const std::string& folder, ExpMapInfo info)
    : info_(std::move(info)), folder_(folder, is_expmap_output) {
  for (const ArraySpec& a : kArrays) {
    const fs::path path = folder_.temp() / (std::string(a.name) + ".npy");
    files_.push_back(std::make_unique<File>(File{path, std::ofstream(path, std::ios::binary | std::ios::trunc)}));
    files_.back()->out << std::string(kHeaderBytes, ' ');  // rewritten by finish()
    if (!files_.back()->out) throw InputError(folder + ": cannot write " + path.filename().string());
  }
}

ExpMapNpyWriter::~ExpMapNpyWriter() = default;

void ExpMapNpyWriter::write(const SeedExpMap& map) {
  const auto out = [&](Slot s) {
    files_[s]->out.write(bytes_.data(), std::streamsize(bytes_.size()));
    bytes_.clear();
  };
  put(bytes_, std::int64_t(counts_.mapped));
  out(offsets);
  for (const std::uint32_t v : map.vertex) put(bytes_, v);
  out(vertex);
  for (const auto& [u, v] : map.uv) put(bytes_, u), put(bytes_, v);
  out(uv);
  put(bytes_, map.frame.u), put(bytes_, map.frame.v), put(bytes_, map.frame.normal);
  out(frame);
  put(bytes_, std::int64_t(map.unmapped));
  out(unmapped);
  put(bytes_, std::int64_t(map.directions));
  out(ray_count);
  for (const auto& f : files_)
    if (!f->out) throw InputError(folder_.path() + ": write failed");
  counts_.add(map);
  unmapped_.push_back(map.unmapped);
}

std::vector<std::vector<std::size_t>> ExpMapNpyWriter::shapes() const {
  const std::size_t s = counts_.seeds, k = counts_.mapped;
  return {{s + 1}, {k}, {k, 2}, {s, 3, 3}, {s}, {s}};  // in Slot order
}

std::string ExpMapNpyWriter::meta() const {
  const std::size_t s = counts_.seeds, k = counts_.mapped;
  const std::vector<std::vector<std::size_t>> shape = shapes();
  nlohmann::json arrays = nlohmann::json::object();
  for (std::size_t i = 0; i < slot_count; ++i)
    arrays[kArrays[i].name] = {{"dtype", kArrays[i].descr}, {"shape", shape[i]}, {"meaning", kArrays[i].meaning}};
  nlohmann::json meta = {{"format", kFormatName},
                         {"version", kFormatVersion},
                         {"mesh", info_.mesh},
                         {"method", info_.method},
                         {"radius", info_.radius},
                         {"rays", info_.rays},
                         {"rays_total", counts_.rays},
                         {"step", info_.step},
                         {"theta", kTheta},
                         {"seeds", info_.seeds},
                         {"seed_count", s},
                         {"mapped", k},
                         {"unmapped", unmapped_},
                         {"unmapped_total", counts_.unmapped},
                         {"arrays", arrays}};
  if (info_.tolerance > 0.0) meta["step"] = "auto", meta["sample_spacing"] = info_.step, meta["tolerance"] = info_.tolerance;
  return meta.dump(2) + "\n";
}

void ExpMapNpyWriter::finish() {
  put(bytes_, std::int64_t(counts_.mapped));  // offsets[S]: one past the last row
  files_[offsets]->out.write(bytes_.data(), std::streamsize(bytes_.size()));
  bytes_.clear();
  const std::vector<std::vector<std::size_t>> shape = shapes();
  for (std::size_t i = 0; i < slot_count; ++i) {
    std::ofstream& out = files_[i]->out;
    out.seekp(0) << npy_header(kArrays[i].descr, shape[i], kHeaderBytes);
    out.close();
    if (!out) throw InputError(folder_.path() + ": write failed");
  }
  commit_npy_folder(folder_, meta());
}

ExpMapCsvWriter::ExpMapCsvWriter(std::ostream& out) : out_(out) { out_ << "seed,vertex,u,v\n"; }

void ExpMapCsvWriter::write(const SeedExpMap& map) {
  TextLine line;
  for (std::size_t i = 0; i < map.vertex.size(); ++i) {
    line << map.index << ',' << map.vertex[i] << ',' << map.uv[i][0] << ',' << map.uv[i][1] << '\n';
    line.append_to(bytes_);
  }
  out_.write(bytes_.data(), std::streamsize(bytes_.size()));
  bytes_.clear();
  if (!out_) throw InputError("expmap: write failed");
  counts_.add(map);
}

}  // namespace geotrace
